"""Unit tests of harness.control.flare against its docstring's formulas.

The flights (tests/integration/test_landing_flight.py) show that the flare lands; these
check each formula of the module docstring on its own, with a reference
written here from that text: the alpha-beta filter, the gear height, the
take-over rule, the sink-rate schedule, the pitch command and its clipping,
and the elevator law with both integrators.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from harness.control.flare import DEG, AlphaBeta, ExpSinkFlare, ExpSinkSettings, NoFlare
from harness.errors import SettingsError
from harness.interfaces import Interval

DT = 0.02
AIRCRAFT = SimpleNamespace(main_gear_x_m=-0.6, camera_offset_x_m=0.9, cg_height_on_ground_m=1.3,
                           camera_offset_z_m=0.25)


def _obs(h_cam=None, theta=None, phase="approach", elevator_deg=-1.5):
    """The flare flies the zero-roll estimates (``height_level``), not the sound intervals'
    centres: the intervals here are lopsided around them, so every test below checks that."""
    if h_cam is None:
        return SimpleNamespace(height=None, height_level=None, phase=phase, elevator_deg=elevator_deg)
    height = {"h": Interval(0.8 * h_cam, 1.05 * h_cam), "theta": Interval(theta - 0.05, theta + 0.01)}
    return SimpleNamespace(height=height, height_level={"h": h_cam, "theta": theta},
                           phase=phase, elevator_deg=elevator_deg)


def _flare(limit_deg=None, **settings):
    f = ExpSinkFlare(**settings)
    ctx = SimpleNamespace(aircraft=AIRCRAFT, frame_period_s=DT)
    if limit_deg is not None:
        ctx.flare_elevator_limit_deg = limit_deg
    f.reset(ctx)
    return f


# ------------------------------------------------------------------ AlphaBeta

def test_alpha_beta_recursion():
    f = AlphaBeta(0.1, 0.4, 0.2)
    assert (f.dt, f.a, f.b) == (0.1, 0.4, 0.2)
    assert f.update(None) == (None, 0.0)            # nothing yet: no position
    assert f.update(float("nan")) == (None, 0.0)    # a non-finite sample is none
    assert f.update(10.0) == (10.0, 0.0)            # the first sample is taken as is
    x, v = 10.0, 0.0
    for z in (9.0, 8.5, None, 7.0, float("inf"), 6.1):
        pred = x + v * 0.1
        if z is None or not math.isfinite(z):
            x = pred                                # predict only, the rate is kept
        else:
            r = z - pred
            x, v = pred + 0.4 * r, v + 0.2 * r / 0.1
        got = f.update(z)
        assert got == pytest.approx((x, v), rel=1e-14, abs=1e-14)
    assert v < 0.0                                  # a descending track


def test_alpha_beta_tracks_a_ramp_without_lag_at_steady_state():
    f = AlphaBeta(0.02, 0.3, 0.03)
    for k in range(2000):
        x, v = f.update(20.0 - 1.5 * k * 0.02)
    assert v == pytest.approx(-1.5, rel=1e-6) and x == pytest.approx(20.0 - 1.5 * 1999 * 0.02, abs=1e-6)


# -------------------------------------------------------------------- settings

def test_pitch_limits_must_be_ordered():
    assert ExpSinkSettings().problems() == []
    assert ExpSinkSettings(theta_min_deg=1.0, theta_max_deg=2.0).problems() == []
    for lo, hi in ((3.0, 3.0), (4.0, 3.0)):
        with pytest.raises(SettingsError, match="theta_min_deg"):
            ExpSinkSettings(theta_min_deg=lo, theta_max_deg=hi)
    with pytest.raises(SettingsError) as err:
        ExpSinkSettings(theta_min_deg=4.0, theta_max_deg=3.0)
    assert "theta_min_deg: 4.0 must be below theta_max_deg 3.0" in str(err.value)


def test_no_flare_never_takes_over():
    f = NoFlare()
    assert f.kind == "none" and f.active is False
    assert f.step(_obs(1.0, 0.05, phase="flare")) is None


# ------------------------------------------------------------------ ExpSinkFlare

def test_reset_reads_the_gear_geometry_and_filters():
    f = _flare(alpha=0.6, beta=0.05, alpha_theta=0.7, beta_theta=0.2)
    assert f.dt == DT
    assert f.gear_dx_m == -0.6 - 0.9
    assert f.gear_dz_m == -1.3 - 0.25
    assert (f.h_filter.dt, f.h_filter.a, f.h_filter.b) == (DT, 0.6, 0.05)
    assert (f.th_filter.dt, f.th_filter.a, f.th_filter.b) == (DT, 0.7, 0.2)
    assert f.started is False and f.int_v == 0.0 and f.int_th == 0.0 and f.log() == {}
    assert f.kind == "exp_sink" and f.active is True
    assert set(f.log_columns) == {"flare_h_gear_m", "flare_vz_mps", "flare_vz_ref_mps", "flare_theta_c_deg"}


def test_gear_height_from_the_camera_height_and_pitch():
    f = _flare()
    for h, th in ((5.0, 0.0), (5.0, 0.1), (2.0, -0.05)):
        want = h + (-1.5) * math.sin(th) + (-1.55) * math.cos(th)
        assert f.gear_height_m(h, th) == pytest.approx(want, rel=1e-14)


def test_holds_until_the_gear_is_below_the_flare_height():
    f = _flare(height_m=6.0)
    assert f.step(_obs()) is None and f.log() == {}            # no height yet
    # gear 0.02 m above the flare height (pitch 0: gear = camera - 1.55 m)
    assert f.step(_obs(6.0 + 1.55 + 0.02, 0.0)) is None and not f.started
    f2 = _flare(height_m=6.0)
    assert f2.step(_obs(6.0 + 1.55 - 0.02, 0.0)) is not None and f2.started
    f3 = _flare(height_m=6.0)
    assert f3.step(_obs(6.0 + 1.55, 0.0)) is not None           # at the height: takes over
    # the flare phase (the runway's beginning left the image) takes over at any height
    f4 = _flare(height_m=6.0)
    assert f4.step(_obs(30.0, 0.0, phase="flare")) is not None and f4.started


def reference(settings: ExpSinkSettings, frames, limit_deg=math.inf):
    """Elevator commands and logs from the docstring's formulas, frames of (h_cam, theta, phase, e);
    ``limit_deg`` the loop's flare elevator limit."""
    hf = AlphaBeta(DT, settings.alpha, settings.beta)
    tf = AlphaBeta(DT, settings.alpha_theta, settings.beta_theta)
    started, int_v, int_th = False, 0.0, 0.0
    out = []
    for h_cam, theta, phase, e in frames:
        h_g = h_cam + (-1.5) * math.sin(theta) + (-1.55) * math.cos(theta)
        h, vz = hf.update(h_g)
        th, q = tf.update(theta)
        if not started and phase != "flare" and h > settings.height_m:
            out.append((None, {}))
            continue
        if not started:
            started, th0, e0, vz0 = True, th, e, vz
        vz_ref = -(max(h, 0.0) / settings.tau_s) - settings.touchdown_sink_mps
        vz_ref = max(vz_ref, min(vz0, -settings.touchdown_sink_mps))    # never below vz at the start
        err_v = vz_ref - vz
        lo, hi = math.radians(settings.theta_min_deg), math.radians(settings.theta_max_deg)
        if settings.hold_off_height_m > 0 and h < settings.hold_off_height_m:   # the floor rises near the ground
            floor_deg = settings.theta_min_deg + (1 - max(h, 0.0) / settings.hold_off_height_m) * (
                settings.hold_off_pitch_deg - settings.theta_min_deg)
            lo = min(max(lo, math.radians(floor_deg)), hi)
        trial = th0 + math.radians(settings.k_v * err_v + settings.k_i * (int_v + err_v * DT))
        if not (trial > hi and err_v > 0 or trial < lo and err_v < 0):   # no wind-up past a limit
            int_v += err_v * DT
        th_c = th0 + math.radians(settings.k_v * err_v + settings.k_i * int_v)
        th_c = min(max(th_c, lo), hi)
        err_th = math.degrees(th - th_c)
        trial = e0 + settings.k_th * err_th + settings.k_q * math.degrees(q) + settings.k_ith * (int_th + err_th * DT)
        if not (trial > limit_deg and err_th > 0 or trial < -limit_deg and err_th < 0):   # nor past the elevator's
            int_th += err_th * DT
        elev = e0 + settings.k_th * err_th + settings.k_q * math.degrees(q) + settings.k_ith * int_th
        out.append((elev, {"flare_h_gear_m": h, "flare_vz_mps": vz, "flare_vz_ref_mps": vz_ref,
                           "flare_theta_c_deg": math.degrees(th_c)}))
    return out


def _descent(n=250, h0=9.0, sink=1.8, theta0=0.02, pitch_rate=0.004):
    """Camera heights and pitches of a descent that pitches up, then flares below the ground."""
    frames = []
    for k in range(n):
        e = -1.5 + 0.01 * k
        frames.append((h0 - sink * k * DT, theta0 + pitch_rate * k * DT * 10, "approach", e))
    return frames


@pytest.mark.parametrize("settings", [
    ExpSinkSettings(),
    ExpSinkSettings(height_m=5.0, tau_s=1.3, touchdown_sink_mps=0.5, k_v=4.0, k_i=2.0, k_th=3.0, k_q=0.5,
                    k_ith=1.0, theta_min_deg=-1.0, theta_max_deg=4.0, alpha=0.5, beta=0.1,
                    alpha_theta=0.8, beta_theta=0.3),
    ExpSinkSettings(hold_off_height_m=0.0),                               # no hold-off
    ExpSinkSettings(hold_off_height_m=3.0, hold_off_pitch_deg=6.0),
    ExpSinkSettings(hold_off_height_m=2.0, hold_off_pitch_deg=12.0, theta_max_deg=8.0),   # floor capped at the max
])
@pytest.mark.parametrize("limit_deg, anti_windup", [(None, False), (2.0, False), (2.0, True)])
def test_commands_follow_the_documented_laws(settings, limit_deg, anti_windup):
    frames = _descent()
    kw = {k: getattr(settings, k) for k in settings.__dataclass_fields__}
    f = _flare(limit_deg, **{**kw, "elevator_anti_windup": anti_windup})
    want = reference(settings, frames, limit_deg if anti_windup else math.inf)
    clipped_lo = clipped_hi = started = beyond = 0
    for (h_cam, theta, phase, e), (w_elev, w_log) in zip(frames, want):
        got = f.step(_obs(h_cam, theta, phase, e))
        log = f.log()
        if w_elev is None:
            assert got is None and log == {}
            continue
        started += 1
        assert got == pytest.approx(w_elev, rel=1e-12, abs=1e-12)
        assert log.keys() == w_log.keys()
        for key in w_log:
            assert log[key] == pytest.approx(w_log[key], rel=1e-12, abs=1e-12), key
        clipped_lo += log["flare_theta_c_deg"] == pytest.approx(settings.theta_min_deg)
        clipped_hi += log["flare_theta_c_deg"] == pytest.approx(settings.theta_max_deg)
        beyond += limit_deg is not None and abs(got) > limit_deg
    # the descent exercised the flare (and at least one of the pitch limits, and the
    # elevator limit where there is one)
    assert started > 100 and clipped_lo + clipped_hi > 0
    assert limit_deg is None or beyond > 10
    assert f.log() is not f._log


def test_a_frame_without_height_predicts_and_keeps_flying():
    f = _flare(height_m=6.0)
    f.step(_obs(6.0, 0.03))
    assert f.started
    e1 = f.step(_obs(5.96, 0.031))
    e2 = f.step(_obs())                           # no height bound this frame: the filters predict
    assert e1 is not None and e2 is not None and f.log()["flare_h_gear_m"] < 6.0 - 1.55


def test_schedule_starts_from_the_sink_at_take_over():
    # vz_ref never below the sink rate at the start (no push-over when the flare begins
    # slower than the schedule), nor above -touchdown_sink
    f = _flare(height_m=6.0, tau_s=2.0, touchdown_sink_mps=0.3)
    h = 3.0 + 1.55
    for k in range(20):                           # level: vz ~ 0 at the take-over
        f.step(_obs(h, 0.0))
    assert f.started
    assert f.log()["flare_vz_ref_mps"] == pytest.approx(-0.3, abs=1e-12)
    assert f.vz_start == 0.0 and f.theta_start == 0.0 and f.e_start == -1.5


def test_no_wind_up_while_the_pitch_command_is_held_at_a_limit():
    """Sinking slower than the schedule with the command at the floor: the integral stops, so
    when the sink later exceeds the schedule the command rises at once (conditional integration)."""
    f = _flare(height_m=6.0, theta_min_deg=-2.0)
    h = 5.0
    f.step(_obs(h + 1.55, 0.0))                 # take-over, pitch 0
    f.h_filter.v = 0.0                          # level: far slower than the schedule's sink
    ints, cmds = [], []
    for _ in range(200):                        # hold the height: err_v < 0, the command runs to the floor
        f.step(_obs(h + 1.55, 0.0))
        ints.append(f.int_v)
        cmds.append(f.log()["flare_theta_c_deg"])
    assert min(cmds) >= -2.0 and cmds[-1] < -1.95          # at the floor ...
    assert ints[-100:] == [ints[-100]] * 100 and ints[-100] > -0.1   # ... and the integral stopped there
    for k in range(30):                         # now a fast sink: err_v > 0
        f.step(_obs(h + 1.55 - 0.2 * (k + 1), 0.0))
    assert f.log()["flare_theta_c_deg"] > 0.0


def test_hold_off_raises_the_lowest_pitch_near_the_ground():
    f = _flare(height_m=6.0, hold_off_height_m=2.0, hold_off_pitch_deg=5.0, theta_min_deg=-2.0)
    f.step(_obs(4.0 + 1.55, 0.0))
    for k in range(200):                        # a slow level pass down to 0.5 m: the loop wants pitch down
        f.step(_obs(max(4.0 - 0.02 * k, 0.5) + 1.55, 0.0))
    log = f.log()
    h = log["flare_h_gear_m"]
    assert h < 2.0
    assert log["flare_theta_c_deg"] >= -2.0 + (1 - h / 2.0) * 7.0 - 1e-9


def test_elevator_anti_windup_stops_the_pitch_integral_at_the_loops_limit():
    """Pitch held far above the command: the elevator runs past the loop's limit. With
    ``elevator_anti_windup`` the pitch integral stops there, so once the pitch falls below the
    command the elevator leaves the limit within a frame; by default (and without a known
    limit) the integral winds on, and the elevator stays."""
    runs = {}
    for limit, on in ((20.0, True), (20.0, False), (None, True)):
        f = _flare(limit, height_m=6.0, elevator_anti_windup=on)
        f.step(_obs(5.0 + 1.55, 0.0))                # take-over at pitch 0
        ints, cmds = [], []
        for _ in range(150):                          # nose 20 deg up: err_th ~ +10 deg or more
            cmds.append(f.step(_obs(5.0 + 1.55, 20 * DEG)))
            ints.append(f.int_th)
        for _ in range(10):                           # then 10 deg below the command's floor
            cmds.append(f.step(_obs(5.0 + 1.55, -12 * DEG)))
        runs[limit, on] = ints, cmds
    ints, cmds = runs[20.0, True]
    assert max(cmds[:150]) > 20.0                     # beyond the limit: the loop clips it
    assert ints[-100:] == [ints[-100]] * 100          # the integral stopped
    assert cmds[150] < 20.0 and cmds[-1] < 0.0        # off the limit at once, then nose-up
    for free in ((20.0, False), (None, True)):
        free_ints, free_cmds = runs[free]
        assert free_ints[-1] > ints[-1] + 20.0 and free_cmds[-1] > 20.0, free
    assert ExpSinkSettings().elevator_anti_windup is False
