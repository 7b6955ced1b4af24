"""The height bound's exits on frames built to reach them.

Mutants that weakened the guard on empty side-line and width-line slope intervals
(``ql``, ``qr``, ``qw``) survived: no rendered flare pose has side edges that are not
straight lines. The frames below (found by a randomized search, as in
test_detector_exits.py; :func:`vision_frames.frame`) make exactly one of the guard's
conditions true each, and must give no bound; the others reach each earlier exit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.vision.height import HeightBound
from vision_frames import CAMERAS, RC, frame

#: (camera, pose (x, y, h [m], roll, pitch, yaw [rad]), modification) per exit
EXITS = [
    ('cc', (-128.720862729, 7.446538772, 17.990161158, -0.030444018, 0.201237629, -0.252988642), ('stretch', 1.037368746)),  # nothing lit
    ('cc', (-278.804921035, -13.922290367, 2.27316659, 0.038583453, -0.057996533, -0.094907602), ('occlude', (320, 460, 66, 152))),  # too few rows between the far end and the near edge
    ('cc', (-74.256899143, -2.372358161, 26.766877731, -0.004615108, 0.056714064, 0.177858443), ('stretch', 1.925594582)),  # too few clean rows
    ('cc', (-36.413702651, -12.876693071, 4.964605464, -0.02487978, 0.02847379, -0.206205636), ('occlude', (115, 115, 49, 177))),  # too few rows clear of the borders
    ('cc', (-65.868529063, 3.62550718, 4.986760254, 0.052020274, 0.196561421, -0.108875904), ('vstretch', 0.721389286)),  # vanishing row unbounded
    ('cc', (-249.733103894, -4.064362816, 20.170764325, -0.030527894, -0.140531861, -0.183832195), ('vstretch', 1.436973097)),  # vanishing column empty
]

#: frames on which exactly one of the guard's conditions holds: (condition, camera, pose, modification)
GUARD = [
    ('left side line', 'cc', (7.09297482, 13.51391089, 6.194304702, 0.04698246, -0.067934886, -0.040146177), ('vstretch', 0.54133867)),
    ('left side line', 'cc', (190.972351962, -11.471231914, 38.727500791, 0.046486227, -0.098416281, 0.073713209), ('vstretch', 1.20494882)),
    ('left side line', 'cc', (279.138852502, 6.244343121, 8.940645168, 0.004710575, 0.110914542, -0.23463376), ('vstretch', 1.504299922)),
    ('right side line', 'cc', (-47.756456867, -0.817560644, 32.100156736, 0.014969701, 0.045810385, 0.193662114), ('stretch', 0.814432616)),
    ('right side line', 'cc', (107.886876891, 10.477089708, 25.955232634, -0.009786857, 0.024976238, 0.048926911), ('vstretch', 1.420575408)),
    ('right side line', 'cc', (-253.333242981, 10.993178154, 35.113451534, 0.048427062, -0.147870965, -0.201387863), ('vstretch', 1.073321992)),
    ('width line slope <= 0', 'small', (272.539730555, 10.695555174, 6.208857222, 0.034485451, -0.203866352, -0.120210165), ('occlude', (130, 219, 1, 167))),
    ('width line slope <= 0', 'cc', (109.782521263, -12.590381735, 32.375169611, -0.046981778, -0.087095048, 0.024924185), ('occlude', (98, 336, 47, 402))),
    ('width line slope <= 0', 'cc', (65.989080174, 10.470389061, 28.235884736, 0.045717211, 0.074643027, -0.124861871), ('occlude', (190, 270, 282, 472))),
]


@pytest.mark.parametrize("camera, pose, modification", EXITS)
def test_each_exit_gives_no_bound(camera, pose, modification):
    assert HeightBound(CAMERAS[camera], RC).bound(frame(camera, pose, modification)) is None


@pytest.mark.parametrize("condition, camera, pose, modification", GUARD, ids=lambda v: v if isinstance(v, str) else "")
def test_an_empty_slope_interval_alone_gives_no_bound(condition, camera, pose, modification):
    assert HeightBound(CAMERAS[camera], RC).bound(frame(camera, pose, modification)) is None


def test_a_beginning_one_row_above_the_bottom_is_in_the_image():
    """The lit band ends on row H - 2: the runway's beginning is inside the image (its bottom
    row is unlit), so the rows it may cross, ceil(tan(3 deg) (w_max + 2)) + 4 above the band's
    end, are skipped; with the band on row H - 1 (beginning below the image) they are not."""
    hb = HeightBound(CAMERAS["cc"], RC)
    image = frame("cc", (-10.0, 0.0, 8.0, 0.0, 0.03490658503988659, 0.0), None)
    H = image.shape[0]
    assert (image[H - 1] != RC.background_level).any()
    cut = hb.bound(image)
    image = image.copy()
    image[H - 1] = RC.background_level
    lit = np.flatnonzero((image != RC.background_level).any(axis=1))
    mask = image != RC.background_level
    w_max = max(int(np.flatnonzero(r)[-1] - np.flatnonzero(r)[0] + 1) for r in mask[lit])
    assert lit[-1] == H - 2
    last_row = lit[-1] - math.ceil(hb.far_slope * (w_max + 2)) - 4
    inside = hb.bound(image)
    assert inside.rows <= last_row - lit[0] + 1 < cut.rows
