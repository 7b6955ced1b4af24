"""The oracle comparison flies on true outputs throughout: besides its estimator, the
controller's Observation carries the true outputs (zero-width intervals) on every measured
frame, while every other estimator's controller gets the camera's intervals."""

from __future__ import annotations

import pytest

import harness
from harness.control.landing_mpc import LandingMPCController
from harness.flight.runner import fly_scenario


class Truths:
    """Observer: the CG's true outputs of every frame, by the components' frame index."""

    def __init__(self):
        self.by_k = {}

    def on_frame(self, frame):
        self.by_k[frame.k] = frame.truth_cg


@pytest.mark.parametrize("kind", ["oracle", "quantized"])
def test_the_controller_sees_true_outputs_only_under_the_oracle(kind, monkeypatch):
    seen = []
    step = LandingMPCController.step

    def record(self, obs):
        seen.append((obs.k, obs.measurement))
        return step(self, obs)

    monkeypatch.setattr(LandingMPCController, "step", record)
    s = harness.load_scenario("linear-headwind5", overrides={
        "controller.kind": "landing_mpc", "estimator.kind": kind, "stop.max_time_s": 3.6,
        "start.wait_for_runway": False})   # the loop's frame index is then the controller's
    truths = Truths()
    fly_scenario(s, observers=[truths])
    measured = [(k, m) for k, m in seen if m is not None]
    assert len(measured) >= 25                    # 3.0-3.6 s under the MPC
    for k, m in measured:
        truth = truths.by_k[k]
        for name in ("y1", "y2", "z"):
            lo, hi = m[name]
            value = getattr(truth, name)
            if kind == "oracle":
                assert lo == hi == value, (k, name)
            else:
                assert lo < hi and lo <= value <= hi, (k, name)
