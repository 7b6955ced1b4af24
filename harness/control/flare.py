r"""The flare: from the slope to touchdown, main gear first, on the camera alone.

A flare component (section ``flare``, its own ``kind``) is stepped every frame
from the controller's engagement on, with the same :class:`~harness.interfaces.Observation`
plus ``obs.height``: sound bounds on the camera's height above the runway and on
its pitch from the runway's side edges (:mod:`harness.vision.height`), and
``obs.height_level``: their point estimates at zero roll. While
the controller flies, ``step`` returns None until the flare takes over; its
first command starts the ``flare`` phase (so does the runway's beginning leaving
the image width, §VII's disengagement). In the flare phase its commands fly.

``none`` (:class:`NoFlare`) never takes over: the paper's held elevator after
disengagement, for the reproduction.

``exp_sink`` (:class:`ExpSinkFlare`): an exponential height-versus-time schedule
tracked through pitch, elevator positive = nose down, degrees from trim::

    h_g      main-gear height [m]: camera height and pitch (zero-roll estimates) through the gear geometry
    vz_hat   sink-rate estimate: alpha-beta filter on h_g
    vz_ref   = -(max(h_g, 0) / tau_s) - touchdown_sink_mps, never below vz at the flare's start
    theta_c  = theta_start + k_v (vz_ref - vz_hat) + k_i int (vz_ref - vz_hat) dt,
               clipped to [theta_min_deg, theta_max_deg]; the integral is not taken in a frame
               whose unclipped command lies beyond a limit in the direction of the error
               (conditional integration, no wind-up at the limits)
    elevator = e_start + k_th (theta - theta_c) + k_q q + k_ith int (theta - theta_c) dt;
               with ``elevator_anti_windup`` (off by default) the integral is not taken in a
               frame whose command lies beyond the loop's flare elevator limit
               (``flare.elevator_limit_deg``) in the direction of the error

The pitch loop's integral winds on while the loop clips the elevator at its limit (26 of 60
flyable quantized and 14 of 60 flyable oracle envelope flares in one count of the envelope). Stopping
it there (``elevator_anti_windup``) landed the same runs and touched down harder
where the flare needs its full effort: in a steep arrival (oracle p0019, -6 m/s of sink at
take-over) the wound integral holds full nose-up while the pitch is still rising to its
command, and the stopped one lets the elevator back off (2.18 against 0.95 m/s at touchdown).

Below ``hold_off_height_m`` of gear height the lowest pitch commanded rises linearly
from ``theta_min_deg`` to ``hold_off_pitch_deg`` at the ground (the hold-off): a fast
arrival (tailwind, light, from far out) floats at a main-gear attitude instead of being
put down nose first by the sink-rate loop.

Above about 10 deg of pitch the c172p's tail skid touches first, and below
about 3.5 deg its nose gear does (its gear geometry): hence the pitch limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

from harness.settings import Settings, setting

DEG = math.pi / 180.0


class AlphaBeta:
    """An alpha-beta filter: a position and its rate from position samples every ``dt``."""

    def __init__(self, dt: float, alpha: float, beta: float):
        self.dt, self.a, self.b = dt, alpha, beta
        self.x = None
        self.v = 0.0

    def update(self, z: float | None) -> tuple[float | None, float]:
        """Take one sample (None: none this frame, predict); return the position and rate."""
        if self.x is None:
            if z is not None and math.isfinite(z):
                self.x = z
            return self.x, self.v
        predicted = self.x + self.v * self.dt
        if z is None or not math.isfinite(z):
            self.x = predicted
            return self.x, self.v
        residual = z - predicted
        self.x = predicted + self.a * residual
        self.v += self.b * residual / self.dt
        return self.x, self.v


class NoFlare:
    """The ``none`` flare: never takes over (after disengagement the elevator is held)."""

    kind = "none"
    active = False

    def step(self, obs) -> None:
        return None


@dataclass(frozen=True)
class ExpSinkSettings(Settings):
    """Settings of the ``exp_sink`` flare."""

    height_m: float = setting(6.0, unit="m", lo=0.5, hi=30, doc="main-gear height at which the flare takes over")
    tau_s: float = setting(2.0, unit="s", lo=0.2, hi=20, doc="time constant of the height schedule")
    touchdown_sink_mps: float = setting(0.3, unit="m/s", lo=0, hi=3, doc="sink rate the schedule ends at")
    k_v: float = setting(6.0, unit="deg/(m/s)", lo=0, doc="pitch command per m/s of sink-rate error")
    k_i: float = setting(3.0, unit="deg/m", lo=0, doc="pitch command per m of integrated sink-rate error")
    k_th: float = setting(2.5, lo=0, doc="elevator deg per deg of pitch error")
    k_q: float = setting(0.3, unit="s", lo=0, doc="elevator deg per deg/s of pitch rate")
    k_ith: float = setting(2.0, unit="1/s", lo=0, doc="elevator deg per deg s of integrated pitch error")
    theta_min_deg: float = setting(-2.0, unit="deg", lo=-20, hi=20, doc="lowest pitch commanded")
    theta_max_deg: float = setting(9.5, unit="deg", lo=-20, hi=20,
                                   doc="highest pitch commanded (the tail skid touches above about 10 deg)")
    hold_off_height_m: float = setting(1.5, unit="m", lo=0, hi=10, doc=(
        "below this main-gear height the lowest pitch commanded rises linearly to hold_off_pitch_deg "
        "at the ground (0: no hold-off)"))
    hold_off_pitch_deg: float = setting(5.0, unit="deg", lo=-20, hi=20,
                                        doc="lowest pitch commanded at the ground when hold_off_height_m > 0")
    elevator_anti_windup: bool = setting(False, doc=(
        "stop the pitch loop's integral in a frame whose elevator command lies beyond the loop's "
        "flare elevator limit in the error's direction (off: it winds on, module docstring)"))
    alpha: float = setting(0.3, lo=0, lo_open=True, hi=1, doc="height filter gain")
    beta: float = setting(0.03, lo=0, hi=1, doc="height filter rate gain")
    alpha_theta: float = setting(0.5, lo=0, lo_open=True, hi=1, doc="pitch filter gain")
    beta_theta: float = setting(0.1, lo=0, hi=1, doc="pitch filter rate gain")

    def problems(self) -> list[str]:
        if self.theta_min_deg >= self.theta_max_deg:
            return [f"theta_min_deg: {self.theta_min_deg!r} must be below theta_max_deg {self.theta_max_deg!r}"]
        return []


class ExpSinkFlare:
    """The ``exp_sink`` flare (module docstring), on the vision height and pitch bounds."""

    kind = "exp_sink"
    active = True
    Settings = ExpSinkSettings
    log_columns = MappingProxyType({"flare_h_gear_m": float("nan"), "flare_vz_mps": float("nan"),
                                    "flare_vz_ref_mps": float("nan"), "flare_theta_c_deg": float("nan")})

    def __init__(self, **settings):
        self.settings = ExpSinkSettings(**settings)

    def reset(self, context) -> None:
        c, ac = self.settings, context.aircraft
        self.dt = context.frame_period_s
        # main gear from the camera, body axes: behind it by the gear's and the camera's offsets,
        # below it by the CG's height on the gear
        self.gear_dx_m = ac.main_gear_x_m - ac.camera_offset_x_m
        self.gear_dz_m = -ac.cg_height_on_ground_m - ac.camera_offset_z_m
        self.h_filter = AlphaBeta(self.dt, c.alpha, c.beta)
        self.th_filter = AlphaBeta(self.dt, c.alpha_theta, c.beta_theta)
        # the loop clips the flare's commands here (elevator_anti_windup); unknown: nan, so the
        # integral is always taken
        self.elevator_limit_deg = float(getattr(context, "flare_elevator_limit_deg", float("nan")))
        self.started = False
        self.int_v = self.int_th = 0.0
        self._log: dict = {}

    def gear_height_m(self, h_cam_m: float, theta_rad: float) -> float:
        """The main gear's height above the runway from the camera's."""
        return h_cam_m + self.gear_dx_m * math.sin(theta_rad) + self.gear_dz_m * math.cos(theta_rad)

    def step(self, obs) -> float | None:
        c = self.settings
        h_g = th_meas = None
        if obs.height_level is not None:
            # the zero-roll estimates: the sound intervals hold for any roll within a few
            # degrees and are wide near the ground, where the wing leveler holds the roll near 0
            th_meas = obs.height_level["theta"]
            h_g = self.gear_height_m(obs.height_level["h"], th_meas)
        h, vz = self.h_filter.update(h_g)
        th, q = self.th_filter.update(th_meas)
        self._log = {}
        if h is None or th is None:
            return None
        if not self.started:
            if obs.phase != "flare" and h > c.height_m:
                return None
            self.started = True
            self.theta_start, self.e_start, self.vz_start = th, obs.elevator_deg, vz
        vz_ref = max(-(max(h, 0.0) / c.tau_s) - c.touchdown_sink_mps, min(self.vz_start, -c.touchdown_sink_mps))
        err_v = vz_ref - vz                  # > 0: sinking faster than wanted: pitch up
        lo, hi = c.theta_min_deg * DEG, c.theta_max_deg * DEG
        if c.hold_off_height_m > 0 and h < c.hold_off_height_m:
            # hold-off: near the ground the pitch may not fall below a touchdown attitude, so a
            # fast arrival floats on its main gear's attitude instead of landing nose first
            share = 1.0 - max(h, 0.0) / c.hold_off_height_m
            lo = min(max(lo, (c.theta_min_deg + share * (c.hold_off_pitch_deg - c.theta_min_deg)) * DEG), hi)
        int_v = self.int_v + err_v * self.dt
        th_c = self.theta_start + (c.k_v * err_v + c.k_i * int_v) * DEG
        # conditional integration: a command held at a pitch limit does not wind the integral
        # further past it (else, after a float at the floor, the final flare never comes)
        if not ((th_c > hi and err_v > 0) or (th_c < lo and err_v < 0)):
            self.int_v = int_v
        th_c = self.theta_start + (c.k_v * err_v + c.k_i * self.int_v) * DEG
        th_c = min(max(th_c, lo), hi)
        err_th = (th - th_c) / DEG
        e_fixed = self.e_start + c.k_th * err_th + c.k_q * q / DEG
        int_th = self.int_th + err_th * self.dt
        trial = e_fixed + c.k_ith * int_th
        lim = self.elevator_limit_deg if c.elevator_anti_windup else math.inf
        if not ((trial > lim and err_th > 0) or (trial < -lim and err_th < 0)):
            self.int_th = int_th
        self._log = {"flare_h_gear_m": h, "flare_vz_mps": vz, "flare_vz_ref_mps": vz_ref,
                     "flare_theta_c_deg": th_c / DEG}
        return e_fixed + c.k_ith * self.int_th

    def log(self) -> dict:
        return dict(self._log)
