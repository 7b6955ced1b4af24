"""ReferencePoint against the module docstring's formulas, written out
independently: the bound is exactly the corners of the (y1, eps) box plus the
yaw and floating-point margins, z's ends are the closed forms padded outward,
y2 passes through, and the truth is the CG's (or the camera's with no lever arm).
The randomized soundness tests only show the bound is wide enough; these pin it
(mutation testing found ~50 changes to these formulas that no test noticed)."""

from __future__ import annotations

import math

import pytest

from harness.vision.camera import CameraConfig
from harness.config import RunwayConfig
from harness.scenario.loader import load_scenario
from harness.vision.measurement import OutputIntervals
from harness.flight.runner import context_for
from harness.plants.jsbsim import JSBSimPlant
from harness.plants.linear import LinearPlant
from harness.vision.reference_point import MAX_YAW_RAD, ReferencePoint

from reference_states import GAMMA, LEVER, state_at

from testpaths import ROOT

ROOT_SCENARIOS = ROOT / "scenarios"


def expected(cam, rw, iv, lever=LEVER, max_yaw=MAX_YAW_RAD):
    mu = cam.fx_px * rw.width_m
    half_h, half_v = math.radians(cam.hfov_deg) / 2, math.radians(cam.vfov_deg) / 2
    lam = min(half_h + max_yaw, math.pi / 2 - 1e-6)
    eps_lo, eps_hi = lever * iv.z_lo / mu, lever * iv.z_hi / (mu * math.cos(lam))

    def y1(y, e):
        psi = -(y + GAMMA)
        return y + math.atan(e * math.sin(psi) / (1 + e * math.cos(psi)))

    corners = [y1(y, e) for y in (iv.y1_lo, iv.y1_hi) for e in (eps_lo, eps_hi)]
    margin = (1 - math.cos(max_yaw)) * eps_hi / (1 - eps_hi) + 1e-12 * (1 + abs(iv.y1_lo) + abs(iv.y1_hi))
    c_lo = 1 / math.sqrt(1 + math.tan(half_h) ** 2 + math.tan(half_v) ** 2)

    def z(zc, c):
        e = lever * zc / mu
        return zc / math.sqrt(1 + e * e + 2 * e * c)

    return (min(corners) - margin, max(corners) + margin, z(iv.z_lo, 1.0) * (1 - 1e-12),
            z(iv.z_hi, c_lo) * (1 + 1e-12))


CAMERAS = {"default": CameraConfig(), "wide 60x45": CameraConfig(hfov_deg=60.0, vfov_deg=45.0),
           "wide 150x120": CameraConfig(hfov_deg=150.0, vfov_deg=120.0)}
INTERVALS = [OutputIntervals(0.01, 0.012, -0.02, -0.018, 700.0, 705.0),
             OutputIntervals(-0.03, -0.029, 0.05, 0.052, 120.0, 121.0),
             OutputIntervals(0.002, 0.0021, 0.0, 0.001, 0.5, 0.6)]


@pytest.mark.parametrize("cam", list(CAMERAS))
@pytest.mark.parametrize("i", range(len(INTERVALS)))
def test_bound_is_the_documented_formula(cam, i):
    cc, rw, iv = CAMERAS[cam], RunwayConfig(), INTERVALS[i]
    k = cc.fx_px / CameraConfig().fx_px * 0.3 if cam == "wide 150x120" else 1.0   # z of the same distances
    iv = OutputIntervals(iv.y1_lo, iv.y1_hi, iv.y2_lo, iv.y2_hi, iv.z_lo * k, iv.z_hi * k)
    out = ReferencePoint(cc, rw, GAMMA, LEVER).to_cg(iv)
    y1_lo, y1_hi, z_lo, z_hi = expected(cc, rw, iv)
    assert out.y1_lo == pytest.approx(y1_lo, abs=2e-14, rel=0)
    assert out.y1_hi == pytest.approx(y1_hi, abs=2e-14, rel=0)
    assert out.z_lo == pytest.approx(z_lo, rel=1e-14, abs=0)
    assert out.z_hi == pytest.approx(z_hi, rel=1e-14, abs=0)
    assert (out.y2_lo, out.y2_hi) == (iv.y2_lo, iv.y2_hi)


def test_nearly_180_degree_camera_cannot_bound_the_lever():
    """cos(lambda_max) is capped just above 0: eps_hi is then huge, never negative."""
    ref = ReferencePoint(CameraConfig(hfov_deg=179.0, vfov_deg=120.0), RunwayConfig(), GAMMA, LEVER)
    assert 0 < ref.cos_lambda_max < 1e-5
    assert ref.to_cg(INTERVALS[2]) is None


def test_small_positive_z_is_bounded():
    """Only z_lo <= 0 is refused (a runway more than mu/z_lo away is still a runway)."""
    ref = ReferencePoint(CameraConfig(), RunwayConfig(), GAMMA, LEVER)
    assert ref.to_cg(INTERVALS[2]) is not None


def test_nan_y1_with_positive_z_is_refused():
    ref = ReferencePoint(CameraConfig(), RunwayConfig(), GAMMA, LEVER)
    assert ref.to_cg(OutputIntervals(float("nan"), 0.01, 0.0, 0.001, 100.0, 101.0)) is None


# ------------------------------------------------------------------ truth


def test_truth_is_the_cgs_and_uses_the_lateral_offset():
    cc, rw = CameraConfig(), RunwayConfig()
    ref = ReferencePoint(cc, rw, GAMMA, LEVER)
    st = state_at(-80.0, 4.0, 9.5, math.radians(-2.0), yaw=math.radians(1.0))
    t = ref.truth(st)
    assert t.y1 == pytest.approx(math.atan(9.5 / -80.0) - GAMMA - math.radians(-2.0), abs=1e-15)
    assert t.y2 == st.theta_rad
    assert t.z == pytest.approx(ref.mu_px / math.sqrt(80.0 ** 2 + 4.0 ** 2 + 9.5 ** 2), rel=1e-15)


@pytest.mark.parametrize("lever", [0.0, 1.0])
def test_truth_without_a_lever_is_the_cameras_pose(lever):
    """With lever 0 the truth is the camera's pose (the linear plant); with any other
    lever the CG's, even when the state's camera pose is elsewhere."""
    cc, rw = CameraConfig(), RunwayConfig()
    ref = ReferencePoint(cc, rw, GAMMA, lever)
    st = state_at(-80.0, 4.0, 9.5, 0.02, lever=3.0)        # camera 3 m ahead
    src = st.camera if lever == 0.0 else None
    px, py, pz = (src.x_m, src.y_m, src.z_m) if src else (st.px_m, st.py_m, st.pz_m)
    t = ref.truth(st)
    assert t.z == pytest.approx(ref.mu_px / math.sqrt(px * px + py * py + pz * pz), rel=1e-15)
    assert t.y1 == pytest.approx(math.atan(pz / px) - GAMMA - 0.02, abs=1e-15)


@pytest.mark.parametrize("px", [0.0, 0.5, 30.0])
def test_truth_past_the_beginning_has_no_y1(px):
    ref = ReferencePoint(CameraConfig(), RunwayConfig(), GAMMA, LEVER)
    t = ref.truth(state_at(px, 0.0, 2.0, 0.0))
    assert math.isnan(t.y1) and math.isfinite(t.z)


def test_truth_close_and_at_the_beginning():
    ref = ReferencePoint(CameraConfig(), RunwayConfig(), GAMMA, LEVER)
    near = ref.truth(state_at(-0.5, 0.0, 0.0, 0.0))           # 0.5 m away: defined
    assert near.z == pytest.approx(ref.mu_px / 0.5) and math.isfinite(near.y1)
    at = ref.truth(state_at(0.0, 0.0, 0.0, 0.0))              # at the point: undefined
    assert math.isnan(at.z) and math.isnan(at.y1)


def test_lever_arm_is_the_airframes_camera_offset_on_jsbsim_only():
    jsb = load_scenario(ROOT_SCENARIOS / "headwind5.yaml")
    plant = JSBSimPlant()
    plant.reset(context_for(jsb))
    assert plant.camera_lever_arm_m == jsb.aircraft.camera_offset_x_m == pytest.approx(1.9)
    assert LinearPlant.camera_lever_arm_m == 0.0
