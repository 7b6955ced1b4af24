"""Random camera poses over the runway for the height bound's tests."""

import math
from harness.config import Pose


def _poses(rng, n, max_roll_deg):
    for _ in range(n):
        h = rng.uniform(0.5, 15.0)
        yield Pose(rng.uniform(-150.0, 300.0), rng.uniform(-3.0, 3.0), h,
                   math.radians(rng.uniform(-max_roll_deg, max_roll_deg)),
                   math.radians(rng.uniform(-4.0, 12.0)), math.radians(rng.uniform(-3.0, 3.0)))
