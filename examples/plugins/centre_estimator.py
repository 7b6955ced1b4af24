"""An estimator plug-in: the basic estimator (the least squares of the intervals' centres),
wrapped to count the frames it was given no measurement and to start fitting late.

Fly it: .venv/bin/harness run examples/plugins/late-basic.yaml

A plug-in may build on a built-in: here ``harness.estimation.estimator.BasicEstimator`` does the
fitting, and the wrapper adds a setting (``skip_frames``) and a counter.
"""

from harness.estimation.estimator import BasicEstimator


class LateBasic:
    """The basic estimator, fed no measurement for its first ``skip_frames`` frames.

    Parameters
    ----------
    skip_frames : int
        frames whose measurement is withheld from the fit at the start [frames].
    """

    def __init__(self, skip_frames: int = 10):
        if skip_frames < 0:
            raise ValueError(f"skip_frames: expected >= 0, got {skip_frames}")
        self.skip_frames = skip_frames
        self.inner = BasicEstimator()
        self.unseen = 0

    def reset(self, context):
        self.inner.reset(context)
        self.unseen = 0

    def step(self, k, measurement, elevator_prev_rad):
        if measurement is None:
            self.unseen += 1
        if k < self.skip_frames:
            measurement = None
        return self.inner.step(k, measurement, elevator_prev_rad)

    def counters(self):
        return {"late_basic_unseen": self.unseen}
