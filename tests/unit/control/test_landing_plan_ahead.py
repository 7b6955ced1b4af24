"""The landing MPC's plan solved a frame ahead (``controller.plan_latency_frames: 1``): frame
``k`` flies the plan solved from frame ``k - 1``'s filtered state, predicted one frame on by
the plan's own model, with frame ``k - 1``'s command; never a plan made for another frame.

The reference here is the solver's own parts called by hand in the same order
(:meth:`LandingMPC.prepare`, :meth:`LandingMPC.ahead`, :meth:`LandingMPC.solve` on a second
instance), and the prediction is written out from the transformed model's definition.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from harness.control.landing_mpc import LandingMPC, LandingMPCController, LandingMPCSettings, PlanProblem
from harness.control.mpc import lti_matrices
from harness.interfaces import Interval

from landing_model import DEG, GAMMA, P, TAU

CTX = SimpleNamespace(frame_period_s=TAU, elevator_limit_deg=12.0, camera=SimpleNamespace(vfov_deg=24.0),
                      glide_slope=SimpleNamespace(gamma_r_rad=GAMMA), aircraft=SimpleNamespace(linear_model=P))
#: the guards off: the command is the plan's own first input
NO_GUARDS = dict(slope_guard_gain=0.0, view_guard_gain=0.0)


def _solver(**settings) -> LandingMPC:
    return LandingMPC(LandingMPCSettings(**settings), TAU, 12.0, 24.0, GAMMA, prior=P)


def _outputs(k: int):
    """A slow pitch and slope-error history: ``theta_p``, ``theta`` [rad] at frames k - 1, k."""
    tp = [0.3 * DEG * math.sin(0.05 * j) for j in (k - 1, k)]
    th = [P.theta_0 + 1.0 * DEG * math.cos(0.04 * j) for j in (k - 1, k)]
    return tp, th


def _observation(k: int, elevator_deg: float):
    tp, th = _outputs(k)
    estimate = SimpleNamespace(params=P, state_outputs=lambda lag=0: (tp, th, "estimated"))
    # intervals about the outputs, y1 = theta_p - theta
    m = {"y1": Interval(tp[1] - th[1] - 0.05 * DEG, tp[1] - th[1] + 0.05 * DEG),
         "y2": Interval(th[1] - 0.1 * DEG, th[1] + 0.1 * DEG), "z": Interval(9.0, 11.0)}
    return SimpleNamespace(k=k, estimate=estimate, measurement=m, elevator_deg=elevator_deg)


def _measured(obs):
    (lo1, hi1), (lo2, hi2) = obs.measurement["y1"], obs.measurement["y2"]
    return ((0.5 * (lo1 + hi1 + lo2 + hi2), 0.5 * (lo2 + hi2)), ((hi1 - lo1 + hi2 - lo2) / math.sqrt(12.0),
                                                                  (hi2 - lo2) / math.sqrt(12.0)))


def test_the_next_frame_s_problem_is_the_state_one_frame_on_by_the_plan_s_model():
    mpc = _solver()
    tp, th = _outputs(40)
    p = mpc.prepare(40, P, tp, th, 1.5 * DEG, None)
    assert isinstance(p, PlanProblem) and p.k == 40
    u = -2.0 * DEG
    nxt = mpc.ahead(p, u)
    A, B, e0 = lti_matrices(P, TAU)
    assert nxt.k == 41 and nxt.u_prev_rad == u and nxt.params == p.params
    # x~(41) = x~(k+1) of frame 40's problem; x~(42) = A~ x~(41) + B~ (u(41 - 1) - e~0)
    np.testing.assert_array_equal(nxt.x0, p.z0)
    np.testing.assert_allclose(nxt.z0, A @ p.z0 + B * (u - e0), rtol=1e-13, atol=1e-15)
    # the time to go runs out: no problem
    late = mpc.ahead(PlanProblem(404, P, p.A, p.B, p.e0, p.x0, p.z0, 0.0), 0.0)
    assert late is None and mpc.counters["invalid_inputs"] == 1


def test_a_second_solver_built_from_the_same_settings_solves_the_same_plan():
    """What the worker process does: its own solver, the problems in frame order."""
    loop, worker = _solver(), _solver()
    u = 0.0
    for k in range(30, 36):
        tp, th = _outputs(k)
        p = loop.prepare(k, P, tp, th, u, None)
        a, b = loop.solve(p, {}), worker.solve(p, {})
        assert a.ok and b.ok
        np.testing.assert_array_equal(a.planned_u_rad, b.planned_u_rad)
        u = a.u_rad


@pytest.mark.parametrize("kalman", [0.05, 0.0])
def test_each_frame_flies_the_plan_solved_from_the_frame_before(kalman):
    c = LandingMPCController(plan_latency_frames=1, kalman_theta_noise_deg=kalman, **NO_GUARDS)
    c.reset(CTX)
    ref, ref_worker = (_solver(kalman_theta_noise_deg=kalman, **NO_GUARDS) for _ in range(2))
    try:
        u_deg, prev = 0.7, None
        for k in range(50, 62):
            obs = _observation(k, u_deg)
            got = c.step(obs)
            tp, th, _ = obs.estimate.state_outputs()
            p = ref.prepare(k, P, tp, th, math.radians(u_deg), _measured(obs) if kalman else None)
            if prev is None:
                assert got is None                    # no plan was made for the first frame: hold
            else:
                want = ref_worker.solve(ref.ahead(prev, math.radians(u_deg)), {})
                assert want.ok and got == pytest.approx(want.elevator_deg, abs=0.0), k
            # the frame after flies the plan made from this frame's problem with this frame's command
            prev = p
            u_deg = u_deg if got is None else got
        counts = c.counters()
        assert counts.get("mpc_no_plan") == 1 and "mpc_plan_stale" not in counts
        plans = c.plans()
        assert plans["latency_frames"] == 1 and plans["count"] == 11
    finally:
        c.close()


def test_a_plan_made_for_another_command_is_not_flown():
    """Through the stepping API a caller's command can replace the controller's: the plan
    assumed the controller's, so the frame holds instead of flying it."""
    c = LandingMPCController(plan_latency_frames=1, **NO_GUARDS)
    c.reset(CTX)
    try:
        first = c.step(_observation(50, 0.0))
        assert first is None
        assert c.step(_observation(51, 0.0)) is not None             # the controller's own hold: flown
        assert c.step(_observation(52, 3.25)) is None                # not the command the plan assumed
        assert c.counters()["mpc_plan_stale"] == 1
        assert c.step(_observation(54, c._ahead.pending[1])) is None  # a frame skipped
        assert c.counters()["mpc_plan_stale"] == 2
    finally:
        c.close()


def test_inside_the_frame_the_controller_is_unchanged():
    """``plan_latency_frames`` 0 (the default): each frame solves its own plan, as
    :meth:`LandingMPC.step`, and no worker is started."""
    c = LandingMPCController(**NO_GUARDS)
    c.reset(CTX)
    ref = _solver(**NO_GUARDS)
    u_deg = 0.0
    for k in range(50, 55):
        obs = _observation(k, u_deg)
        got = c.step(obs)
        tp, th, _ = obs.estimate.state_outputs()
        want = ref.step(k, P, tp, th, math.radians(u_deg), measured=_measured(obs))
        assert got == want.elevator_deg
        u_deg = got
    assert c._pool is None and c.worker_timing() == (0.0, 0.0)
    assert c.plans()["count"] == 0


def test_the_setting_is_bounded():
    from harness.errors import ScenarioError
    from harness.scenario.loader import load_scenario

    with pytest.raises(ScenarioError, match="plan_latency_frames"):
        load_scenario("smoke", ["controller.plan_latency_frames=2"])
    assert load_scenario("smoke", ["controller.plan_latency_frames=1"]).cores == 2
    assert load_scenario("smoke", ["controller.plan_latency_frames=1", "estimator.latency_frames=2"]).cores == 3
