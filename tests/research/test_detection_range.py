"""The camera's range (research/detection_range.py): where each resolution stops
seeing the runway, the edge the envelope reports apart from the controller's failures."""

from __future__ import annotations

import pytest

from research.detection_range import measured_share


@pytest.mark.parametrize("width, height, near_m, far_m", [(320, 240, 600, 800), (640, 480, 1400, 1600)])
def test_each_resolution_sees_the_runway_up_to_its_range_and_not_beyond(width, height, near_m, far_m):
    assert measured_share(width, height, near_m) == 1.0
    assert measured_share(width, height, far_m) == 0.0
