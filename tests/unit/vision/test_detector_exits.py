"""Every exit of the detector's stage chain, reached by a frame built for it.

Several exits share a reason word for word (three "too few rows", two "runway
beginning rows ambiguous", two "runway beginning is not a straight line"), and
the pinned poses of test_vision_golden.py reach only some of them, so a mutant
that changed one exit's reason or condition survived. Each frame here was found
by a randomized search (rendered poses with yaw up to 35 deg and roll up to
16 deg, modified as :func:`vision_frames.frame` describes; the roll exit's frame by a
search over pitches down to -75 deg, 30 of 3,000 frames) and checked, with a
line tracer, to leave the detector through the exit its comment names. The test pins the reason and ``Why`` of each.
"""

from __future__ import annotations

import numpy as np
import pytest

from harness.vision.detector import Detector, NotSeen, Why
from vision_frames import CAMERAS, RC, frame
from detector_exit_cases import EXITS  # noqa: F401  (shared with other tests)


WHY = {
    "runway out of view": Why.OUT_OF_VIEW,
    "runway beginning below the image": Why.BEGINNING_BELOW_IMAGE,
    "runway beginning not fully within image width": Why.BEGINNING_BEYOND_WIDTH,
    "side edge is a vertical image line (occluder?)": Why.OCCLUDED,
    "runway narrower or wider than its known size allows (occluded?)": Why.OCCLUDED,
    "side edge bends into a vertical image line (occluder?)": Why.OCCLUDED,
    "marker not found": Why.MARKER_NOT_VISIBLE,
    "marker not fully within image": Why.MARKER_NOT_VISIBLE,
}


@pytest.mark.parametrize("reason, camera, pose, modification", EXITS, ids=lambda v: v if isinstance(v, str) else "")
def test_each_exit_is_reached_with_its_reason(reason, camera, pose, modification):
    result = Detector(CAMERAS[camera], RC).detect(frame(camera, pose, modification))
    assert isinstance(result, NotSeen)
    assert (result.why, result.reason) == (WHY.get(reason, Why.GEOMETRY_UNBOUNDED), reason)


def test_a_marker_cut_by_one_side_border_only_is_not_seen():
    """The exit's condition is "cut by either border": this frame's marker bar touches the
    right border only, while the runway's beginning is inside the image."""
    reason, camera, pose, modification = next(e for e in EXITS if e[0] == "marker not fully within image")
    image = frame(camera, pose, modification)
    cols = np.flatnonzero((image == RC.marker_level).any(axis=0))
    W = image.shape[1]
    assert (cols[0] < 1) != (cols[-1] > W - 2)
    assert isinstance(Detector(CAMERAS[camera], RC).detect(image), NotSeen)



def test_foreign_grey_levels_without_level_classification_are_corrupt():
    """A tolerant detector that does not classify levels (salt filter only) rejects a frame with
    a grey level the renderer never draws before any stage runs."""
    from harness.vision.detector import ImageTolerance

    image = frame("cc", (-300.0, 0.0, 33.0, 0.0, 0.0, 0.0), None).copy()
    image[10, 10] = 77
    det = Detector(CAMERAS["cc"], RC, ImageTolerance(level_classification=False, salt_filter=True))
    result = det.detect(image)
    assert isinstance(result, NotSeen)
    assert (result.why, result.reason) == (Why.IMAGE_CORRUPT, "unexpected grey levels (noise or blur)")
    image[10, 10] = RC.background_level
    assert not isinstance(det.detect(image), NotSeen)
