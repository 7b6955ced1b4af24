"""Built-in components slowed down, for the tests that a run's bytes do not depend on how fast
its workers are: importable by name, so that a spawned worker process can load them."""

from __future__ import annotations

import time

from harness.control.landing_mpc import LandingMPC, LandingMPCController
from harness.estimation.estimator import QuantizedEstimator

#: how long each slowed fit or plan sleeps [s]
FIT_SLEEP_S = 0.25
PLAN_SLEEP_S = 0.06


class SlowQuantizedEstimator(QuantizedEstimator):
    """The quantized estimator, each fit FIT_SLEEP_S slower (its results unchanged)."""

    def step(self, *args, fit=True, **kw):
        if fit:
            time.sleep(FIT_SLEEP_S)
        return super().step(*args, fit=fit, **kw)


class SlowSolveLandingMPC(LandingMPC):
    """The landing MPC, each solve PLAN_SLEEP_S slower (its results unchanged)."""

    def solve(self, problem, counters, t0=None):
        time.sleep(PLAN_SLEEP_S)
        return super().solve(problem, counters, t0)


class SlowPlanController(LandingMPCController):
    """The landing MPC controller whose plan worker solves with :class:`SlowSolveLandingMPC`."""

    solver_class = SlowSolveLandingMPC
