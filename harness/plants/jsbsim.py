"""The true dynamics: JSBSim's stock c172p flying a power-off approach, or with
``power: trim`` a stabilized approach at a constant throttle closed in the flare.

This is the only module that imports :mod:`jsbsim`.

Runway frame (§IV-A): origin at the runway's beginning, ``x`` toward the
runway (north: the runway heading is 0 deg true), ``y`` to the left (west),
``z`` up. The aircraft starts ``start.distance_m`` south of the runway.

Elevator: as in the paper, the plant takes the deflection in degrees from
trim (positive = trailing edge down = nose down). The trim deflection is
found at reset: the elevator and angle of attack that zero the pitch and
normal accelerations (``accelerations/qdot-rad_sec2``, ``wdot-ft_sec2``) at
the start airspeed on the air-relative path that holds the glide slope in
the scenario's wind (a power-off c172p cannot also zero ``udot`` there, so
JSBSim's own trim refuses). The absolute deflection (``fcs/elevator-pos-deg``)
is trim + command, clipped to the airframe's range and mapped onto the
asymmetric normalized command (-1 -> ``elevator_min_deg``, +1 ->
``elevator_max_deg``).

Lateral motion is outside the paper's scope: a true-state wing leveler on the
aileron and a heading hold on the rudder keep the aircraft aligned.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import jsbsim
import numpy as np

from harness.config import PlantState, Pose
from harness.errors import PlantError
from harness.interfaces import Command, LateralCommand, LateralTruth, as_command
from harness.resources import data_dir
from harness.settings import Settings, setting

FT = 0.3048
#: fsolve's finite-difference step (relative, squared) in the powered trim: the engine's steady
#: state is found iteratively, so its thrust is smooth only above ~1e-6; the default step is 1e-8
_TRIM_EPSFCN = 1e-8


#: c172p.xml's ground reactions: unit 0 the nose gear, 1 and 2 the main gear, the rest structure
NOSE_GEAR_UNITS = (0,)
MAIN_GEAR_UNITS = (1, 2)
KNOWN_GEAR_UNITS = 3

_WGS84_A = 6378137.0
_WGS84_E2 = 6.69437999014e-3
_LAT0_DEG = 40.0
_LON0_DEG = -88.0


def _quiet():
    # The banner and model-loading chatter go to stdout at debug level 1.
    try:
        jsbsim.FGJSBBase().debug_lvl = 0
    except Exception:  # older bindings without the attribute: only cosmetic
        pass


#: JSBSim functions that scale lift and drag near the ground (c172p.xml)
GROUND_EFFECT_FUNCTIONS = ("aero/function/kCLge", "aero/function/kCDge")
#: suffix of a model's no-ground-effect variant in the harness's ``aircraft/jsbsim/``
NO_GROUND_EFFECT_SUFFIX = "-noge"


@dataclass(frozen=True)
class JSBSimSettings(Settings):
    """The ``jsbsim`` plant's own settings (the airframe, wind and start are
    the scenario's shared sections)."""

    ground_effect: bool = setting(True, doc=(
        "the airframe's ground effect (kCLge, kCDge); false: its variant "
        "`aircraft/jsbsim/<jsbsim_model>-noge/` with both tables 1 (the paper's plant has none)"))
    power: str = setting("idle", choices=("idle", "trim"), doc=(
        "`idle`: the engine not running, the paper's power-off glide (it keeps the no-thrust "
        "assumption, and bleeds airspeed or sinks below the slope on long approaches); `trim`: the "
        "throttle that holds the start airspeed on the glide slope in the run's wind and weight, "
        "found at reset and held to the flare (it keeps the balance assumption instead)"))
    flaps_deg: float = setting(0.0, unit="deg", lo=0, hi=30, doc=(
        "flap deflection for the approach (the c172p's notches are 0, 10, 20, 30); with `power: trim` "
        "the trim adds flaps in 10-deg steps, up to 30, where the path is steeper than the idle glide"))
    throttle_close_s: float = setting(2.0, unit="s", lo=0, hi=30, doc=(
        "with `power: trim`, the time over which the throttle closes to idle from the flare's start"))


def jsbsim_version() -> str:
    """The installed jsbsim's version (the plant is the one module that imports jsbsim)."""
    import jsbsim

    return jsbsim.__version__


def stock_model_xml(model: str) -> Path:
    """The stock JSBSim aircraft file of ``model`` shipped inside the jsbsim package."""
    return Path(jsbsim.get_default_root_dir()) / "aircraft" / model / f"{model}.xml"


def without_ground_effect(xml_text: str) -> str:
    """``xml_text`` (a JSBSim aircraft file) with every ground-effect table's values set to 1.

    The tables of :data:`GROUND_EFFECT_FUNCTIONS` keep their breakpoints
    (``aero/h_b-mac-ft``); every output becomes ``1.0000``, so lift and drag
    no longer change near the ground. Nothing else in the text changes.

    Raises
    ------
    PlantError
        If the text lacks one of the functions.
    """
    out = xml_text
    for name in GROUND_EFFECT_FUNCTIONS:
        block = re.search(rf'<function name="{re.escape(name)}">.*?</function>', out, flags=re.S)
        if block is None:
            raise PlantError(f"the aircraft file has no {name} function")
        data = re.search(r"<tableData>(.*?)</tableData>", block.group(0), flags=re.S)
        rows = re.sub(r"(?m)^([ \t]*\S+[ \t]+)\S+[ \t]*$", r"\g<1>1.0000", data.group(1))
        start = block.start() + data.start(1)
        out = out[:start] + rows + out[block.start() + data.end(1):]
    return out


class JSBSimPlant:
    """JSBSim c172p with the harness's initial conditions and lateral hold.

    Parameters
    ----------
    ground_effect : bool
        False flies the airframe's no-ground-effect variant
        (:func:`without_ground_effect`); :meth:`reset` takes the airframe,
        weight, wind, start, glide slope, physics step and seed from the run
        context.
    """

    kind = "jsbsim"
    Settings = JSBSimSettings

    def __init__(self, ground_effect: bool = True, power: str = "idle", flaps_deg: float = 0.0,
                 throttle_close_s: float = 2.0):
        self.ground_effect = bool(ground_effect)
        self.power = power
        self.flaps_deg = self.approach_flaps_deg = float(flaps_deg)
        self._flaps_written = False
        self.throttle_close_s = float(throttle_close_s)
        self.trim_throttle = 0.0
        self.trim_pitch_deg = None
        self._closing_from_s = None
        self.scenario = None
        self.aircraft = None
        self._n_sub = 1
        self._fdm = None
        self._lat0 = math.radians(_LAT0_DEG)
        phi = self._lat0
        s2 = math.sin(phi) ** 2
        self._m_per_rad_lat = _WGS84_A * (1 - _WGS84_E2) / (1 - _WGS84_E2 * s2) ** 1.5
        self._m_per_rad_lon = _WGS84_A / math.sqrt(1 - _WGS84_E2 * s2) * math.cos(phi)
        self._t = 0.0

    # ------------------------------------------------------------------ setup

    def _check(self, ok, what):
        if not ok:
            raise PlantError(f"JSBSim {what} returned False at t = {self._t:.3f} s")

    def reset(self, context) -> PlantState:
        """Create the FDM and put the aircraft at the context's initial state."""
        self.scenario = s = context
        self.aircraft = ac = context.aircraft
        self._n_sub = int(context.steps_per_frame)
        _quiet()
        fdm = jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        self._load_model(fdm, ac.jsbsim_model)
        fdm.set_dt(s.sim_dt_s)
        fdm["simulation/randomseed"] = int(s.seed)

        load = s.weight_lb - ac.empty_weight_lb - ac.fuel_lb
        if load < 0:
            raise PlantError(
                f"weight_lb {s.weight_lb} is below empty weight + fuel "
                f"({ac.empty_weight_lb + ac.fuel_lb} lb)"
            )
        for i in range(5):
            try:
                fdm[f"inertia/pointmass-weight-lbs[{i}]"] = 0.0
            except KeyError:
                break
        per_station = load / len(ac.load_stations)
        for i in ac.load_stations:
            fdm[f"inertia/pointmass-weight-lbs[{i}]"] = per_station

        self.flaps_deg, self._flaps_written = self.approach_flaps_deg, False
        if self.power == "trim":
            self.trim_elevator_deg, self.trim_alpha_deg, self.trim_throttle = self._trim_powered(fdm)
            self.trim_pitch_deg = self.trim_alpha_deg + self._glide_path()[1]
        else:
            self.trim_elevator_deg, self.trim_alpha_deg = self._trim(fdm)
            self.trim_throttle = 0.0
        self._closing_from_s = None

        height_m = s.start.distance_m / s.glide_slope.ratio + s.start.height_offset_m
        ground_speed = s.start.airspeed_mps - s.wind.headwind_mps
        fdm["ic/terrain-elevation-ft"] = 0.0
        fdm["ic/lat-geod-deg"] = _LAT0_DEG
        fdm["ic/long-gc-deg"] = _LON0_DEG
        fdm["ic/h-agl-ft"] = height_m / FT
        st = s.start
        # the runway heads north (a lateral start sets its heading and bank last, _lateral_start)
        fdm["ic/psi-true-deg"] = 0.0
        fdm["ic/phi-deg"] = 0.0
        if st.lateral_offset_m:
            # y (left) is west: a longitude west of the runway's
            fdm["ic/long-gc-deg"] = _LON0_DEG - math.degrees(st.lateral_offset_m / self._m_per_rad_lon)
        if self.power == "trim":
            # A stabilized approach: on the slope in the trim just found, the velocity along
            # the glide slope over the ground (the wind is set after run_ic, so the initial
            # condition's velocity is the ground's) and the pitch of the air-relative trim.
            if s.start.pitch_deg != 0.0 or s.start.pitch_rate_degps != 0.0:
                raise PlantError("plant.power: trim starts stabilized on the slope in its trim: "
                                 f"start.pitch_deg ({s.start.pitch_deg:g}) and start.pitch_rate_degps "
                                 f"({s.start.pitch_rate_degps:g}) must be 0")
            tas, gamma_air, _ = self._glide_path()
            gamma_ground = math.degrees(math.atan(1.0 / s.glide_slope.ratio))
            vg_slope = self._ground_speed_on_slope()
            # (JSBSim keeps the climb angle when the ground speed is set after it: speed first)
            fdm["ic/vg-fps"] = vg_slope * math.cos(math.radians(gamma_ground)) / FT
            fdm["ic/gamma-deg"] = -gamma_ground
            fdm["ic/beta-deg"] = 0.0
            fdm["ic/theta-deg"] = self.trim_pitch_deg
            fdm["ic/q-rad_sec"] = 0.0
        else:
            # Level velocity, so alpha = theta; the trim left its own alpha in the IC.
            fdm["ic/gamma-deg"] = 0.0
            fdm["ic/alpha-deg"] = s.start.pitch_deg
            fdm["ic/beta-deg"] = 0.0
            fdm["ic/theta-deg"] = s.start.pitch_deg
            # The field notes' recipe: with ic/vw-* the airspeed came out 10 m/s off.
            # Set the ground speed, run_ic, then set the wind before the first step.
            fdm["ic/vg-fps"] = ground_speed / FT
            fdm["ic/q-rad_sec"] = math.radians(s.start.pitch_rate_degps)
        if st.heading_deg or st.bank_deg or s.wind.crosswind_mps:
            self._lateral_start(fdm)
        self._set_flaps(fdm)
        self._check(fdm.run_ic(), "run_ic()")
        fdm["atmosphere/wind-north-fps"] = -s.wind.headwind_mps / FT
        # a crosswind from the right (east) blows toward the west, the runway frame's +y
        fdm["atmosphere/wind-east-fps"] = -s.wind.crosswind_mps / FT if s.wind.crosswind_mps else 0.0
        fdm["atmosphere/wind-down-fps"] = 0.0
        turb = s.wind.turbulence
        if turb.enabled:
            fdm["atmosphere/randomseed"] = int(s.seed)
            fdm["atmosphere/turb-type"] = 3
            fdm["atmosphere/turbulence/milspec/severity"] = turb.severity
            fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = (
                turb.wind_at_20ft_mps / FT
            )
        if self.power == "trim":
            # the engine runs on from the trim at its RPM there (a second start would put the
            # propeller on another, wrong steady state: JSBSim's iteration depends on its start)
            fdm["fcs/throttle-cmd-norm"] = self.trim_throttle
        else:
            # Power off: the engine is not started by run_ic(); make sure anyway.
            fdm["fcs/throttle-cmd-norm"] = 0.0
            fdm["fcs/mixture-cmd-norm"] = 0.0
            fdm["propulsion/engine/set-running"] = 0
        fdm["fcs/pitch-trim-cmd-norm"] = 0.0
        fdm["fcs/elevator-cmd-norm"] = 0.0
        self._fdm = fdm
        self._next_gust = 0
        self._t = 0.0
        self._lat_origin = fdm["position/lat-geod-rad"]
        self._lon_origin = fdm["position/long-gc-rad"]
        self._x_offset = -s.start.distance_m
        self._y_offset = st.lateral_offset_m
        return self.state()

    def crab_rad(self, horizontal_airspeed_mps: float) -> float:
        """The heading [rad, nose left positive] that holds the track along the runway with
        the air-relative velocity along the nose (horizontally ``horizontal_airspeed_mps``) in
        the run's crosswind (negative: into a wind from the right)."""
        cw = self.scenario.wind.crosswind_mps
        return -math.asin(max(-0.99, min(0.99, cw / horizontal_airspeed_mps)))

    def _lateral_start(self, fdm) -> None:
        """A start with a heading, a bank or a crosswind: the attitude (nose at the crab plus
        ``start.heading_deg``, the bank) and the ground velocity of an air-relative velocity
        along the nose (no sideslip) at the start airspeed and path (level power-off, the
        trim's path with ``power: trim``), the steady wind added: with ``start.heading_deg`` 0
        the track is the runway's axis."""
        s, st = self.scenario, self.scenario.start
        tas = st.airspeed_mps
        if self.power == "trim":
            gamma_air, theta_deg = math.radians(self._glide_path()[1]), self.trim_pitch_deg
        else:
            gamma_air, theta_deg = 0.0, st.pitch_deg
        nose = math.radians(st.heading_deg) + self.crab_rad(tas * math.cos(gamma_air))
        air = (tas * math.cos(gamma_air) * math.cos(nose), tas * math.cos(gamma_air) * math.sin(nose),
               tas * math.sin(gamma_air))
        ground = (air[0] - s.wind.headwind_mps, air[1] + s.wind.crosswind_mps, air[2])
        # JSBSim's local frame: north (the runway's x), east (-y), down (-z); attitude first
        fdm["ic/psi-true-deg"] = -math.degrees(nose)
        fdm["ic/theta-deg"] = theta_deg
        fdm["ic/phi-deg"] = st.bank_deg
        fdm["ic/vn-fps"] = ground[0] / FT
        fdm["ic/ve-fps"] = -ground[1] / FT
        fdm["ic/vd-fps"] = -ground[2] / FT

    def _load_model(self, fdm, model: str) -> None:
        """The stock ``model``, or with ``ground_effect`` false its shipped no-ground-effect variant."""
        if self.ground_effect:
            self._check(fdm.load_model(model), f"load_model({model!r})")
            return
        variant = model + NO_GROUND_EFFECT_SUFFIX
        folder = data_dir("aircraft") / "jsbsim"
        if not (folder / variant / f"{variant}.xml").is_file():
            raise PlantError(f"plant.ground_effect: false needs {folder / variant / (variant + '.xml')} "
                             f"(scripts/make_no_ground_effect.py {model} writes it)")
        self._check(fdm.load_model_with_paths(variant, str(folder), fdm.get_engine_path(), fdm.get_systems_path()),
                    f"load_model({variant!r})")

    def _ground_speed_on_slope(self) -> float:
        """The ground speed along the glide slope [m/s] at the start airspeed in the run's wind."""
        s = self.scenario
        g = math.atan(1.0 / s.glide_slope.ratio)
        hw, tas = s.wind.headwind_mps, s.start.airspeed_mps
        return -hw * math.cos(g) + math.sqrt(max(tas**2 - (hw * math.sin(g)) ** 2, 1.0))

    def _glide_path(self):
        """The start airspeed [m/s], the air-relative path angle [deg] that holds the glide
        slope over the ground in the run's wind, and the trim's height [ft]."""
        s = self.scenario
        tas = s.start.airspeed_mps
        gamma_ground = math.atan(1.0 / s.glide_slope.ratio)
        # Ground speed along the slope and the air-relative path angle that holds it.
        hw = s.wind.headwind_mps
        # |v_air|^2 = (vg cos g + hw)^2 + (vg sin g)^2 = tas^2, solve for vg
        c, sn = math.cos(gamma_ground), math.sin(gamma_ground)
        vg = -hw * c + math.sqrt(max(tas**2 - (hw * sn) ** 2, 1.0))
        gamma_air = -math.degrees(math.asin(min(vg * sn / tas, 0.99)))
        height_ft = max(s.start.distance_m / s.glide_slope.ratio, 10.0) / FT
        return tas, gamma_air, height_ft

    def _trim_ic(self, fdm, tas, gamma_air, height_ft, alpha_deg, e_norm, throttle: float = 0.0) -> None:
        fdm["ic/h-agl-ft"] = height_ft
        fdm["ic/vt-kts"] = tas / 0.514444444
        fdm["ic/gamma-deg"] = gamma_air
        fdm["ic/alpha-deg"] = alpha_deg
        fdm["ic/q-rad_sec"] = 0.0
        fdm["ic/psi-true-deg"] = 0.0
        fdm["fcs/throttle-cmd-norm"] = float(throttle)
        fdm["fcs/elevator-cmd-norm"] = float(e_norm)
        self._set_flaps(fdm)
        self._check(fdm.run_ic(), "run_ic() during trim")
        fdm["fcs/throttle-cmd-norm"] = float(throttle)

    def _trim(self, fdm):
        """Elevator [deg] and alpha [deg] that hold the glide with zero pitch
        and normal acceleration (see the module docstring)."""
        from scipy.optimize import fsolve

        tas, gamma_air, height_ft = self._glide_path()

        def residual(v):
            alpha_deg, e_norm = v
            self._trim_ic(fdm, tas, gamma_air, height_ft, alpha_deg, e_norm)
            fdm["fcs/elevator-cmd-norm"] = float(e_norm)
            self._check(fdm.run(), "run() during trim")
            return [fdm["accelerations/qdot-rad_sec2"], fdm["accelerations/wdot-ft_sec2"] / 32.174]

        sol, info, ier, msg = fsolve(residual, [4.0, -0.2], full_output=True, xtol=1e-10)
        if ier != 1 or max(abs(v) for v in info["fvec"]) > 1e-6 or not (-1 < sol[1] < 1):
            raise PlantError(
                f"could not trim the {self.aircraft.name} for a power-off glide at "
                f"{tas} m/s TAS (air path {gamma_air:.2f} deg): {msg.strip()}"
            )
        residual(sol)
        return float(fdm["fcs/elevator-pos-deg"]), float(sol[0])

    def _set_flaps(self, fdm) -> None:
        """The flaps at :attr:`flaps_deg`, set before an initial condition (no deflection:
        nothing written, so a flapless run's properties stay JSBSim's own)."""
        if self.flaps_deg > 0 or self._flaps_written:
            fdm["fcs/flap-cmd-norm"] = self.flaps_deg / 30.0
            fdm["fcs/flap-pos-deg"] = self.flaps_deg
            self._flaps_written = True

    @staticmethod
    def _engine_on(fdm, throttle: float) -> None:
        """The engine running at ``throttle`` with its propeller at the steady RPM (mixture and
        magnetos as a pilot sets them for the approach)."""
        fdm["fcs/mixture-cmd-norm"] = 1.0
        fdm["propulsion/magneto_cmd"] = 3
        fdm["fcs/throttle-cmd-norm"] = float(throttle)
        fdm.get_propulsion().init_running(-1)
        fdm.get_propulsion().get_steady_state()

    def _trim_powered(self, fdm):
        """Elevator [deg], alpha [deg] and throttle [0-1] that hold the start airspeed on the
        air-relative path of the glide slope: zero pitch, normal and axial accelerations, the
        engine at its steady RPM (JSBSim's own trim does not trim the c172p's piston engine).

        For a throttle, the elevator and alpha zero the pitch and normal accelerations as the
        power-off trim does; the throttle is then the root of the axial acceleration on
        [0, 1] (bracketed, so a slope that needs less than idle or more than full power is
        told apart from a solver that did not converge)."""
        from scipy.optimize import brentq, fsolve

        s = self.scenario
        tas, gamma_air, height_ft = self._glide_path()
        self._engine_on(fdm, 0.2)
        guess = [4.0, -0.2]

        def at(throttle):
            """(alpha, e_norm, udot [g]) trimmed in pitch and heave at ``throttle``."""
            def residual(v):
                alpha_deg, e_norm = v
                self._trim_ic(fdm, tas, gamma_air, height_ft, alpha_deg, e_norm, throttle)
                fdm.get_propulsion().get_steady_state()
                fdm["fcs/elevator-cmd-norm"] = float(e_norm)
                self._check(fdm.run(), "run() during trim")
                return [fdm["accelerations/qdot-rad_sec2"], fdm["accelerations/wdot-ft_sec2"] / 32.174]

            sol, info, ier, msg = fsolve(residual, guess, full_output=True, xtol=1e-10, epsfcn=_TRIM_EPSFCN)
            if max(abs(v) for v in info["fvec"]) > 1e-6 or not (-1 < sol[1] < 1):
                raise PlantError(f"plant.power: trim: no elevator trims the pitch at throttle {throttle:.2f} "
                                 f"({msg.strip()})")
            residual(sol)
            guess[:] = sol       # the next throttle starts from here
            return float(sol[0]), float(sol[1]), fdm["accelerations/udot-ft_sec2"] / 32.174

        where = (f"{tas:g} m/s TAS on the {gamma_air:.2f}-deg air path ({s.wind.headwind_mps:g} m/s headwind, "
                 f"{s.weight_lb:g} lb)")
        # the axial acceleration grows with the throttle: bracket its root from idle up; a path
        # steeper than the idle glide takes flaps first (10-deg notches, to 30)
        lo = 0.0
        while at(lo)[2] > 0:
            if self.flaps_deg >= 30.0:
                raise PlantError(f"plant.power: trim: holding {where} needs less than idle with 30 deg of flaps "
                                 "(the path is steeper than the idle glide); fly it with plant.power: idle, "
                                 "another airspeed or another start")
            self.flaps_deg = min(30.0, 10.0 * (self.flaps_deg // 10.0 + 1.0))
            guess[:] = [4.0, -0.2]
        hi = None
        for step in range(1, 11):
            try:
                if at(step / 10)[2] >= 0:
                    hi = step / 10
                    break
            except PlantError:
                break         # beyond the power the elevator can trim
            lo = step / 10
        if hi is None:
            raise PlantError(f"plant.power: trim: holding {where} needs more power than the engine gives at a "
                             f"trimmable elevator (throttle above {lo:.1f}); fly it with plant.power: idle, "
                             "another airspeed or another start")
        guess[:] = at(lo)[:2]
        throttle = brentq(lambda x: at(x)[2], lo, hi, xtol=1e-10)
        alpha_deg, e_norm, udot = at(throttle)
        if abs(udot) > 1e-6:
            raise PlantError(f"plant.power: trim: the throttle for {where} did not converge (udot {udot:.2g} g)")
        return float(fdm["fcs/elevator-pos-deg"]), alpha_deg, float(throttle)

    def start_flare(self) -> None:
        """The flare has started: with ``power: trim`` the throttle closes to idle over
        ``throttle_close_s`` from now."""
        if self.power == "trim" and self._closing_from_s is None:
            self._closing_from_s = self._t

    def _throttle_now(self) -> float:
        if self._closing_from_s is None:
            return self.trim_throttle
        if self.throttle_close_s <= 0:
            return 0.0
        left = 1.0 - (self._t - self._closing_from_s) / self.throttle_close_s
        return self.trim_throttle * min(max(left, 0.0), 1.0)

    # ------------------------------------------------------------------ stepping

    def _elevator_norm(self, elevator_deg: float) -> float:
        ac = self.aircraft
        if elevator_deg >= 0:
            return elevator_deg / ac.elevator_max_deg
        return -elevator_deg / ac.elevator_min_deg

    # local NED components of where each gust blows (the runway heads north, its left is west)
    _GUST_AXES = {"head": (-1.0, 0.0, 0.0), "tail": (1.0, 0.0, 0.0), "up": (0.0, 0.0, -1.0),
                  "down": (0.0, 0.0, 1.0), "left": (0.0, 1.0, 0.0), "right": (0.0, -1.0, 0.0)}

    def _start_gusts(self):
        gusts = self.scenario.wind.gusts
        while self._next_gust < len(gusts) and self._t + 1e-9 >= gusts[self._next_gust].t_s:
            g = gusts[self._next_gust]
            fdm = self._fdm
            x, y, z = self._GUST_AXES[g.direction]
            fdm["atmosphere/cosine-gust/startup-duration-sec"] = g.ramp_s
            fdm["atmosphere/cosine-gust/steady-duration-sec"] = g.steady_s
            fdm["atmosphere/cosine-gust/end-duration-sec"] = g.ramp_s
            fdm["atmosphere/cosine-gust/magnitude-ft_sec"] = g.magnitude_mps / FT
            fdm["atmosphere/cosine-gust/frame"] = 3
            fdm["atmosphere/cosine-gust/X-velocity-ft_sec"] = x
            fdm["atmosphere/cosine-gust/Y-velocity-ft_sec"] = y
            fdm["atmosphere/cosine-gust/Z-velocity-ft_sec"] = z
            fdm["atmosphere/cosine-gust/start"] = 1
            self._next_gust += 1

    def lateral_truth(self) -> LateralTruth:
        """The true bank, roll rate, heading from the runway axis and yaw rate (runway frame's
        signs), on which a true-state reference's lateral law is evaluated."""
        fdm = self._fdm
        psi = fdm["attitude/psi-rad"]
        return LateralTruth(fdm["attitude/phi-rad"], fdm["velocities/p-rad_sec"],
                            -math.atan2(math.sin(psi), math.cos(psi)), -fdm["velocities/r-rad_sec"])

    def _lateral(self, lateral: LateralCommand) -> None:
        fdm = self._fdm
        if lateral.law is not None:
            aileron, rudder = lateral.law(self.lateral_truth())
        else:
            aileron, rudder = lateral.aileron_norm, lateral.rudder_norm
        # positive aileron rolls right (field notes)
        fdm["fcs/aileron-cmd-norm"] = float(aileron)
        fdm["fcs/rudder-cmd-norm"] = float(rudder)

    def step(self, command: Command) -> PlantState:
        """Fly ``command`` for one frame: its elevator [deg from trim] held, its lateral
        command held (or its law evaluated at every physics step); return the new state."""
        if self._fdm is None:
            raise PlantError("step() before reset()")
        command = as_command(command)
        elevator_deg = command.elevator_deg
        if not math.isfinite(elevator_deg):
            raise PlantError(f"elevator command is not finite: {elevator_deg!r}")
        lateral = command.lateral
        if lateral.law is None and not (math.isfinite(lateral.aileron_norm) and math.isfinite(lateral.rudder_norm)):
            raise PlantError(f"lateral command is not finite: aileron {lateral.aileron_norm!r}, "
                             f"rudder {lateral.rudder_norm!r}")
        ac = self.aircraft
        absolute = float(np.clip(self.trim_elevator_deg + elevator_deg, ac.elevator_min_deg, ac.elevator_max_deg))
        fdm = self._fdm
        fdm["fcs/elevator-cmd-norm"] = self._elevator_norm(absolute)
        for _ in range(self._n_sub):
            if self.power == "trim":
                fdm["fcs/throttle-cmd-norm"] = self._throttle_now()
            self._start_gusts()
            self._lateral(lateral)
            self._check(fdm.run(), "run()")
            self._t += self.scenario.sim_dt_s
        return self.state()

    # ------------------------------------------------------------------ state

    def state(self) -> PlantState:
        fdm = self._fdm
        lat = fdm["position/lat-geod-rad"]
        lon = fdm["position/long-gc-rad"]
        x = (lat - self._lat_origin) * self._m_per_rad_lat + self._x_offset
        y = -(lon - self._lon_origin) * self._m_per_rad_lon
        if self._y_offset:
            y += self._y_offset
        z = fdm["position/h-agl-ft"] * FT
        vx = fdm["velocities/v-north-fps"] * FT
        vy = -fdm["velocities/v-east-fps"] * FT
        vz = -fdm["velocities/v-down-fps"] * FT
        theta = fdm["attitude/theta-rad"]
        roll = fdm["attitude/phi-rad"]
        psi = fdm["attitude/psi-rad"]
        yaw = -math.atan2(math.sin(psi), math.cos(psi))
        q = fdm["velocities/thetadot-rad_sec"]
        values = (x, y, z, vx, vz, theta, roll, yaw, q)
        if not all(math.isfinite(v) for v in values):
            raise PlantError(f"JSBSim state is not finite at t = {self._t:.3f} s: {values}")
        ac = self.aircraft
        fwd = np.array([math.cos(theta) * math.cos(yaw), math.cos(theta) * math.sin(yaw), math.sin(theta)])
        up = _body_up(roll, theta, yaw)
        cam = np.array([x, y, z]) + ac.camera_offset_x_m * fwd + ac.camera_offset_z_m * up
        wow = bool(fdm["gear/wow"])
        parts = self.contact_parts() if wow else ()
        airspeed = fdm["velocities/vt-fps"] * FT
        alpha = fdm["aero/alpha-rad"]
        if self._t == 0.0:
            # JSBSim sees the wind written after run_ic() only from the first step on
            wind = self.scenario.wind
            vxa = vx + wind.headwind_mps
            if wind.crosswind_mps or self.scenario.start.heading_deg:
                airspeed = math.sqrt(vxa * vxa + (vy - wind.crosswind_mps) ** 2 + vz * vz)
            else:
                airspeed = math.hypot(vxa, vz)
            alpha = theta - math.atan2(vz, vxa)
        return PlantState(
            t_s=self._t,
            px_m=x,
            pz_m=z,
            vx_mps=vx,
            vz_mps=vz,
            theta_rad=theta,
            q_radps=q,
            airspeed_mps=airspeed,
            alpha_rad=alpha,
            camera=Pose(float(cam[0]), float(cam[1]), float(cam[2]), roll, theta, yaw),
            on_ground=wow,
            py_m=y,
            vy_mps=vy,
            roll_rad=roll,
            yaw_rad=yaw,
            elevator_deg=fdm["fcs/elevator-pos-deg"] - self.trim_elevator_deg,
            contact_parts=parts,
            throttle=float(fdm["fcs/throttle-cmd-norm"]) if self.power == "trim" else 0.0,
            engine_rpm=float(fdm["propulsion/engine/engine-rpm"]) if self.power == "trim" else 0.0,
        )

    def contact_parts(self) -> tuple[str, ...]:
        """The parts on the ground: ``main``, ``nose``, ``structure`` (in that order)."""
        fdm = self._fdm
        parts = []
        if any(fdm[f"gear/unit[{i}]/WOW"] for i in MAIN_GEAR_UNITS):
            parts.append("main")
        if any(fdm[f"gear/unit[{i}]/WOW"] for i in NOSE_GEAR_UNITS):
            parts.append("nose")
        if self.structure_contact():
            parts.append("structure")
        return tuple(parts)

    def structure_contact(self) -> bool:
        """True when a contact point other than the gear touches the ground."""
        fdm = self._fdm
        i = KNOWN_GEAR_UNITS
        while True:
            try:
                if fdm[f"contact/unit[{i}]/WOW"]:
                    return True
            except KeyError:
                return False
            i += 1

    @property
    def camera_lever_arm_m(self) -> float:
        """The camera's distance ahead of the CG, whose signals the model describes."""
        return float(self.aircraft.camera_offset_x_m)

    def info(self) -> dict:
        """Facts for summary.json: the trim found at reset (and with ``power: trim`` the
        approach throttle)."""
        out = {"trim_elevator_deg": self.trim_elevator_deg}
        if self.power == "trim":
            out.update(power="trim", trim_throttle=self.trim_throttle, trim_pitch_deg=self.trim_pitch_deg)
        if self.power == "trim" or self.flaps_deg > 0:
            out["flaps_deg"] = self.flaps_deg
        return out

    @property
    def state_columns(self) -> tuple[str, ...]:
        """The extra ``timeseries.csv`` columns this plant's states carry: with ``power: trim``
        the throttle and the engine's RPM (none power-off, so its files stay as they were)."""
        return ("throttle", "engine_rpm") if self.power == "trim" else ()

    def weight_lb(self) -> float:
        return float(self._fdm["inertia/weight-lbs"])

    def property(self, name: str) -> float:
        """Read any JSBSim property (tests and diagnostics)."""
        return float(self._fdm[name])


def _body_up(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Body z (up) axis in the runway frame for R = Rz(yaw) Ry(-pitch) Rx(roll)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    # Rx(roll) e_z = (0, -sr, cr); Ry(-pitch) maps (x, y, z) -> (x cp - z sp, y, x sp + z cp)
    x, y, z = 0.0, -sr, cr
    x, z = x * cp - z * sp, x * sp + z * cp
    return np.array([x * cy - y * sy, x * sy + y * cy, z])
