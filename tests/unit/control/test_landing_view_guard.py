"""The landing MPC's view guard (``controller.view_guard_gain``): a model-free limit on the
plan's first input from the measured intervals (harness.control.landing_mpc).

The command is written down here from the setting's text: past an edge by ``d`` (the measured
``y1`` centre beyond the FOV rows' bounds, or the measured pitch ``y2`` beyond the pitch band)
the command is at least ``g d`` from trim toward the inside, else the plan's own.
"""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from harness.control.landing_mpc import LandingMPCController
from harness.control.mpc import EstimateController
from harness.interfaces import Interval

from landing_model import DEG, GAMMA, P, TAU  # noqa: F401  (the shared model and frame period)

CTX = SimpleNamespace(frame_period_s=TAU, elevator_limit_deg=12.0, camera=SimpleNamespace(vfov_deg=24.0),
                      glide_slope=SimpleNamespace(gamma_r_rad=GAMMA), aircraft=SimpleNamespace(linear_model=P))
# the FOV rows' bounds on y1 with the default 1.5 deg margin, and the default pitch band
Y1_MIN, Y1_MAX = -12.0 * DEG - GAMMA + 1.5 * DEG, 12.0 * DEG - GAMMA - 1.5 * DEG
PITCH_MIN, PITCH_MAX = -4.0 * DEG, 10.0 * DEG


def _guarded(plan_deg, y1, theta, gain=3.0, monkeypatch=None):
    """The controller's command when its plan gives ``plan_deg`` (None: hold) and the
    measured intervals are centred on ``y1``, ``theta`` [rad]."""
    c = LandingMPCController(view_guard_gain=gain, slope_guard_gain=0.0)
    c.reset(CTX)
    monkeypatch.setattr(EstimateController, "step", lambda self, obs: plan_deg)
    m = {"y1": Interval(y1 - 1e-3, y1 + 1e-3), "y2": Interval(theta - 2e-3, theta + 2e-3), "z": Interval(9.0, 11.0)}
    obs = SimpleNamespace(k=0, measurement=m, elevator_deg=-5.0)
    return c.step(obs), c.counters().get("view_guard", 0)


@pytest.mark.parametrize("y1, theta, want", [
    (Y1_MIN - 1.0 * DEG, 0.0, 3.0),                    # beginning 1 deg low in the image: 3 deg nose down
    (Y1_MIN + 0.1 * DEG, PITCH_MAX + 0.5 * DEG, 1.5),  # pitch 0.5 deg above the band
    (Y1_MIN - 0.5 * DEG, PITCH_MAX + 1.0 * DEG, 3.0),  # both: the larger
    (Y1_MAX + 2.0 * DEG, 0.0, -6.0),                   # beginning 2 deg high: 6 deg nose up
    (0.0, PITCH_MIN - 1.0 * DEG, -3.0),                # pitch 1 deg below the band
])
def test_past_an_edge_the_command_turns_back(y1, theta, want, monkeypatch):
    got, n = _guarded(-12.0 if want > 0 else 12.0, y1, theta, monkeypatch=monkeypatch)
    assert got == pytest.approx(want, rel=1e-12) and n == 1


@pytest.mark.parametrize("plan", [4.0, -12.0, None])
def test_inside_the_edges_the_plan_flies(plan, monkeypatch):
    assert _guarded(plan, 0.0, 2.0 * DEG, monkeypatch=monkeypatch) == (plan, 0)


def test_a_plan_already_turning_back_is_kept(monkeypatch):
    assert _guarded(5.0, Y1_MIN - 1.0 * DEG, 0.0, monkeypatch=monkeypatch) == (5.0, 0)
    assert _guarded(-7.0, Y1_MAX + 2.0 * DEG, 0.0, monkeypatch=monkeypatch) == (-7.0, 0)


def test_a_held_command_is_guarded_too(monkeypatch):
    # the plan failed (None: hold the last command, -5 deg here): past the bottom edge the guard flies
    assert _guarded(None, Y1_MIN - 1.0 * DEG, 0.0, monkeypatch=monkeypatch) == (pytest.approx(3.0), 1)


def test_on_by_default_and_off_at_zero(monkeypatch):
    assert LandingMPCController().settings.view_guard_gain == 3.0
    assert _guarded(-12.0, Y1_MIN - 1.0 * DEG, PITCH_MAX + 1.0 * DEG, gain=0.0, monkeypatch=monkeypatch) == (-12.0, 0)


def test_without_a_measurement_the_plan_flies(monkeypatch):
    c = LandingMPCController(view_guard_gain=3.0, slope_guard_gain=0.0)
    c.reset(CTX)
    monkeypatch.setattr(EstimateController, "step", lambda self, obs: -12.0)
    assert c.step(SimpleNamespace(k=0, measurement=None, elevator_deg=0.0)) == -12.0


# ------------------------------------------------------------------ slope guard

def _slope_obs(thp_lo_deg, thp_hi_deg, k=0, held_deg=-5.0):
    """An observation at frame ``k`` whose measured slope error theta_p = y1 + y2 spans
    [thp_lo_deg, thp_hi_deg] (y2 = 1 deg +- 0.1 deg), the last command ``held_deg``."""
    th = Interval(0.9 * DEG, 1.1 * DEG)
    y1 = Interval(thp_lo_deg * DEG - th.lo, thp_hi_deg * DEG - th.hi)
    assert y1.lo < y1.hi
    return SimpleNamespace(k=k, measurement={"y1": y1, "y2": th, "z": Interval(9.0, 11.0)}, elevator_deg=held_deg)


def _slope_guarded(plan_deg, thp_lo_deg, thp_hi_deg, gain=10.0, d0=0.5, view_gain=0.0, held_deg=-5.0,
                   monkeypatch=None):
    """The command when the plan gives ``plan_deg`` (None: hold ``held_deg``) and the measured
    slope error spans [thp_lo_deg, thp_hi_deg] (:func:`_slope_obs`)."""
    c = LandingMPCController(slope_guard_gain=gain, slope_guard_deg=d0, view_guard_gain=view_gain,
                             slope_guard_after_s=0.0)
    c.reset(CTX)
    monkeypatch.setattr(EstimateController, "step", lambda self, obs: plan_deg)
    return c.step(_slope_obs(thp_lo_deg, thp_hi_deg, held_deg=held_deg)), c.counters().get("slope_guard", 0)


@pytest.mark.parametrize("lo, hi, want", [
    (0.8, 1.2, -3.0),      # wholly 0.3 deg past 0.5 below the slope: 3 deg nose up
    (1.5, 2.5, -10.0),     # the interval's near end counts: 1 deg past
    (-2.0, -1.1, 6.0),     # above the slope, 0.6 deg past: 6 deg nose down
])
def test_off_the_slope_the_command_turns_back(lo, hi, want, monkeypatch):
    got, n = _slope_guarded(12.0 if want < 0 else -12.0, lo, hi, monkeypatch=monkeypatch)
    assert got == pytest.approx(want, rel=1e-9) and n == 1


@pytest.mark.parametrize("lo, hi", [(0.3, 0.9), (-0.9, -0.2), (-0.4, 0.4)])
def test_an_interval_that_reaches_the_allowed_band_leaves_the_plan(lo, hi, monkeypatch):
    assert _slope_guarded(12.0, lo, hi, monkeypatch=monkeypatch) == (12.0, 0)
    assert _slope_guarded(-12.0, lo, hi, monkeypatch=monkeypatch) == (-12.0, 0)


def test_the_slope_guard_keeps_a_plan_already_turning_back_and_is_on_by_default(monkeypatch):
    assert _slope_guarded(-12.0, 1.5, 2.5, monkeypatch=monkeypatch) == (-12.0, 0)   # more than -10
    assert _slope_guarded(12.0, -2.0, -1.1, monkeypatch=monkeypatch) == (12.0, 0)   # more than +6
    defaults = LandingMPCController().settings
    assert (defaults.slope_guard_gain, defaults.slope_guard_deg, defaults.slope_guard_after_s) == (10.0, 0.5, 2.0)
    assert _slope_guarded(12.0, 1.5, 2.5, gain=0.0, monkeypatch=monkeypatch) == (12.0, 0)


def test_a_held_command_is_slope_guarded_too(monkeypatch):
    # the plan failed (None: hold the last command): held far enough nose-up, it stays held;
    # held level, 1 deg past the band below the slope, the guard flies 10 deg nose up
    assert _slope_guarded(None, 1.5, 2.5, held_deg=-12.0, monkeypatch=monkeypatch) == (None, 0)
    assert _slope_guarded(None, 1.5, 2.5, held_deg=0.0, monkeypatch=monkeypatch) == (pytest.approx(-10.0), 1)


def test_the_view_guard_acts_after_the_slope_guard(monkeypatch):
    # above the slope the slope guard asks for nose down (+6 deg); a pitch 1 deg below the band
    # asks the view guard for nose up (-3 deg), and the view guard wins
    c = LandingMPCController(slope_guard_gain=10.0, view_guard_gain=3.0, slope_guard_after_s=0.0)
    c.reset(CTX)
    monkeypatch.setattr(EstimateController, "step", lambda self, obs: -12.0)
    th = Interval(PITCH_MIN - 1.1 * DEG, PITCH_MIN - 0.9 * DEG)
    y1 = Interval(-1.5 * DEG - th.lo, -1.1 * DEG - th.hi)
    got = c.step(SimpleNamespace(k=0, measurement={"y1": y1, "y2": th, "z": Interval(9.0, 11.0)}, elevator_deg=0.0))
    assert got == pytest.approx(-3.0) and c.counters()["slope_guard"] == 1 and c.counters()["view_guard"] == 1


def test_the_slope_guard_waits_its_delay_after_the_first_step_and_again_after_a_reset(monkeypatch):
    # slope_guard_after_s = 2 s = 100 frames of TAU. The first step (frame 105) has no
    # measurement and still starts the delay; 1 deg past the band below the slope, the guard
    # flies from frame 205, not at 204. (205 - 105) * TAU in floating point is a rounding
    # under 2 s: the delay is counted in frames.
    assert 205 * TAU - 105 * TAU < 2.0
    c = LandingMPCController(slope_guard_gain=10.0, slope_guard_after_s=2.0, view_guard_gain=0.0)
    c.reset(CTX)
    monkeypatch.setattr(EstimateController, "step", lambda self, obs: 12.0)
    assert c.step(SimpleNamespace(k=105, measurement=None, elevator_deg=0.0)) == 12.0
    got = [c.step(_slope_obs(1.5, 2.5, k=k)) for k in (204, 205)]
    assert got[0] == 12.0 and got[1] == pytest.approx(-10.0)
    assert c.counters()["slope_guard"] == 1
    c.reset(CTX)   # a new run: its first step starts the delay again
    assert [c.step(_slope_obs(1.5, 2.5, k=k)) for k in (205, 304)] == [12.0, 12.0]
