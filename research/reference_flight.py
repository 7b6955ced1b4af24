"""TRUE-STATE reference flights (not vision): where the power-off c172p can fly the slope at all.

Evidence for the envelope's limits: if a flight that knows the true state fails
somewhere, a vision-only controller has no margin there either. Nothing here is used by a
run; it flies the harness's JSBSim plant directly.

``glide WEIGHT_LB HEADWIND_MPS [V ...]``
    the steady power-off glide at each airspeed V (a true-state airspeed and pitch hold from
    a 3000 m start): the air-mass glide ratio V/sink and the ground ratio (V - headwind)/sink.
    A 1:9 slope can be held in steady flight only if some ground ratio reaches 9.
``track KEY=VALUE ...``
    a true-state glide-path tracker (height and flight-path errors -> pitch -> elevator, the
    same +-12 deg limit, no field of view) until the ``exp_sink`` flare takes over (at its
    ``height_m``, 6 m of main-gear height by default), on the true height and pitch; the flare
    is stepped every frame, as in a run, and scenario overrides (``flare.*`` too) apply to headwind5.

``envelope SWEEP_DIR``
    the tracker flown at every point of a sampled sweep (its wind, start distance, weight and
    turbulence; camera and estimator do not matter to it): ``reference.csv`` and
    ``reference.md`` in the sweep folder, with each estimator's landing rate over all points
    and over the *flyable* runs: where the true-state reference lands and the run's camera saw
    the runway at all.

Usage: ``python scripts/reference_flight.py glide 2405 5``,
``python scripts/reference_flight.py track start.distance_m=1000`` or
``python scripts/reference_flight.py envelope results/sweeps/envelope-landing``
"""

from __future__ import annotations

from collections import Counter

import json

import argparse
import csv
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from harness.flight.runner import context_for, make_component
from harness.scenario.loader import load_scenario
from harness.runfolder.storage import write_text_atomic
from harness.flight.supervisor import contact_outcome, lateral_contact
from harness.interfaces import member, Outcome
from harness.sweep.figures import rate_text
from harness.interfaces import Command, Interval, LateralObservation
from harness.control.lateral import VisionLateral, reference_command
from harness.scenario.sections import settings_kwargs
from harness.plants.jsbsim import JSBSimPlant

#: the pitch loop both flights share: elevator deg per deg of pitch error, per deg/s, per deg s
K_TH, K_Q, K_I = 1.5, 0.3, 1.0
LIMIT_DEG = 12.0


class PitchHold:
    """A true-state pitch loop on the elevator (nose down positive)."""

    def __init__(self, dt: float):
        self.dt, self.integral = dt, 0.0

    def command(self, state, theta_c: float) -> float:
        err = math.degrees(state.theta_rad - theta_c)
        self.integral += err * self.dt
        return float(np.clip(K_TH * err + K_Q * math.degrees(state.q_radps) + K_I * self.integral,
                             -LIMIT_DEG, LIMIT_DEG))


def glide(weight_lb: float, headwind_mps: float, airspeeds) -> list[dict]:
    """The steady glide at each airspeed (the mean over 25-40 s of a held airspeed)."""
    out = []
    for v in airspeeds:
        s = load_scenario("base", [f"weight_lb={weight_lb}", f"wind.headwind_mps={headwind_mps}",
                                   "start.distance_m=3000", f"start.airspeed_mps={v}"])
        plant, hold = JSBSimPlant(), PitchHold(s.frame_period_s)
        lateral = reference_command(s.lateral)
        st = plant.reset(context_for(s))
        i_v, samples = 0.0, []
        for k in range(int(40 / s.frame_period_s)):
            ev = st.airspeed_mps - v
            i_v += ev * s.frame_period_s
            st = plant.step(Command(hold.command(st, math.radians(0.8 * ev + 0.1 * i_v)), lateral))
            if k * s.frame_period_s > 25:
                samples.append((-st.vz_mps, st.airspeed_mps, st.vx_mps))
        sink, va, vg = np.mean(samples, axis=0)
        out.append({"airspeed_mps": va, "sink_mps": sink, "air_ratio": va / sink, "ground_ratio": vg / sink})
    return out


def track(overrides) -> dict:
    """Fly headwind5 (with ``overrides``) down the slope and flare on the true state.

    The scenario's ``flare`` section (``flare.kind`` forced to ``exp_sink``; its settings apply)
    is stepped every frame from ``controller.engage_s`` on, as the run loop steps it, so its
    height and pitch filters are warm when it takes over (its own height test) and its schedule
    starts from the sink rate flown. The run's flare gets the vision bounds; this one the truth.

    The lateral axis: with ``lateral.kind: vision`` the vision controller's law on the true
    bank, heading and offset (zero-width intervals: centre line, crab, decrab, roll-out), else
    the scenario's ``true_state_hold``; the first contact is judged across the runway too."""
    s = load_scenario("headwind5", list(overrides) + ["flare.kind=exp_sink"])
    ctx = context_for(s)
    # the scenario's plant (its power setting too), as a run builds it
    plant, hold = make_component(s.plant), PitchHold(s.frame_period_s)
    lateral = reference_command(s.lateral)   # the wings level and the nose on the axis, on the true state
    tracker = None
    if s.lateral.kind == VisionLateral.kind:
        tracker = VisionLateral(**settings_kwargs(s.lateral.settings))
        tracker.reset(ctx)
    st = plant.reset(ctx)
    flare = make_component(s.flare)
    flare.reset(ctx)
    gamma = math.atan(1.0 / s.glide_slope.ratio)
    # the pitch the law holds on the slope: the powered trim's own, else the power-off glide's 2 deg
    info = member("plant", plant, "info")
    base_rad = math.radians((info() if info is not None else {}).get("trim_pitch_deg", 2.0))
    u, flare_at = 0.0, None
    for k in range(int(120 / s.frame_period_s)):
        below_m = -st.px_m * math.tan(gamma) - st.pz_m
        obs = SimpleNamespace(phase="mpc" if flare_at is None else "flare", elevator_deg=u, height={
            "h": Interval(st.camera.z_m, st.camera.z_m), "theta": Interval(st.theta_rad, st.theta_rad)},
            height_level={"h": st.camera.z_m, "theta": st.theta_rad})
        command = flare.step(obs) if k * s.frame_period_s >= s.controller.engage_s else None
        if command is None:
            shallow = math.atan2(st.vz_mps, st.vx_mps) + gamma
            theta_c = min(max(base_rad + 0.02 * below_m - shallow, math.radians(-6)), math.radians(12))
            u = hold.command(st, theta_c)
        else:
            if flare_at is None:
                flare_at = {"x_m": st.px_m, "height_error_m": -below_m, "airspeed_mps": st.airspeed_mps}
                start_flare = member("plant", plant, "start_flare")
                if start_flare is not None:
                    start_flare()            # a powered approach closes its throttle, as in a run
            u = float(np.clip(command, -s.flare.elevator_limit_deg, s.flare.elevator_limit_deg))
        if tracker is not None:
            cam = st.camera
            truth = {"roll": Interval(cam.roll_rad, cam.roll_rad), "yaw": Interval(cam.yaw_rad, cam.yaw_rad),
                     "offset": Interval(cam.y_m, cam.y_m), "h": Interval(cam.z_m, cam.z_m)}
            lateral = tracker.step(LateralObservation(t=k * s.frame_period_s, k=k, frame_period_s=s.frame_period_s,
                                                      phase="mpc" if flare_at is None else "flare", intervals=truth))
        st = plant.step(Command(u, lateral))
        if st.on_ground:
            contact = {"parts": st.contact_parts, "vz_mps": st.vz_mps, "px_m": st.px_m,
                       **lateral_contact(st, s.runway.width_m, s.aircraft.main_gear_x_m,
                                         s.aircraft.main_gear_half_track_m)}
            outcome, why = contact_outcome(contact, s.stop, s.runway.length_m)
            return {"flare_start": flare_at, "first_contact": st.contact_parts, "x_m": st.px_m,
                    "y_m": st.py_m, "sink_mps": -st.vz_mps, "pitch_deg": math.degrees(st.theta_rad),
                    "airspeed_mps": st.airspeed_mps, "outcome": str(outcome), "outcome_reason": why}
    return {"flare_start": flare_at, "first_contact": None, "outcome": str(Outcome.TIMEOUT),
            "outcome_reason": "no ground contact in 120 s"}


#: the sweep columns a reference flight takes (the camera, the estimator and the excitation do not fly it)
POINT_KEYS = ("wind.headwind_mps", "start.distance_m", "weight_lb", "wind.turbulence.enabled",
              "wind.turbulence.severity", "wind.turbulence.wind_at_20ft_mps", "wind.crosswind_mps",
              "start.lateral_offset_m", "start.heading_deg", "start.bank_deg", "lateral.kind")


def _overrides(point: dict) -> list[str]:
    """``--set`` overrides of a summary.csv point (its booleans are written 1/0 there)."""
    out = []
    for k, v in point.items():
        if v == "" or (k.startswith("wind.turbulence.") and k != "wind.turbulence.enabled"
                       and point.get("wind.turbulence.enabled") in ("0", "False", "false")):
            continue
        if k.endswith(".enabled"):
            v = "true" if v in ("1", "True", "true") else "false"
        out.append(f"{k}={v}")
    return out


def envelope(sweep_dir: Path) -> str:
    """Fly the reference at every point of the sweep in ``sweep_dir``; write ``reference.csv``
    and ``reference.md`` there and return the markdown."""
    with open(sweep_dir / "summary.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    keys = [k for k in POINT_KEYS if rows and k in rows[0]]
    refs: dict[tuple, dict] = {}
    for r in rows:
        point = tuple(r[k] for k in keys)
        if point not in refs:
            refs[point] = track(_overrides(dict(zip(keys, point))))
    table = ["\t".join(keys + ["reference_outcome", "reference_x_m", "reference_sink_mps"])]
    for point, ref in refs.items():
        table.append("\t".join(list(point) + [ref["outcome"], f"{ref.get('x_m', float('nan')):.1f}",
                                              f"{ref.get('sink_mps', float('nan')):.2f}"]))
    write_text_atomic(sweep_dir / "reference.csv", "\n".join(r.replace("\t", ",") for r in table) + "\n")
    reaches = {p for p, ref in refs.items() if ref["outcome"] == str(Outcome.LANDED)}

    def where(r) -> str:
        if tuple(r[k] for k in keys) not in reaches:
            return "reference"
        # a run that never detected the runway started beyond its camera's range
        return "flyable" if r.get("detected_frames", "1") not in ("0", "0.0") else "camera"

    by_est: dict[str, list] = {}
    for r in rows:
        by_est.setdefault(r.get("estimator.kind", "?"), []).append(r)
    landed = str(Outcome.LANDED)

    def rate(rs) -> str:
        return rate_text(sum(r["outcome"] == landed for r in rs), len(rs))

    md = [f"# True-state reference over `{sweep_dir.name}`", "",
          f"The TRUE-STATE slope tracker and flare (`scripts/reference_flight.py`, not vision) flown at each of "
          f"the sweep's {len(refs)} points (its {', '.join(f'`{k}`' for k in keys)}) lands at "
          f"{rate_text(len(reaches), len(refs))} of them. A run is *flyable* where the reference lands and the "
          "run's camera detected the runway at all (0 detected frames: the start lies beyond the camera's "
          "range); a vision-only controller has no margin elsewhere.", "",
          "| estimator | landed, all runs | landed, flyable runs | landed, reference does not land "
          "| landed, runway never detected |", "|---|---|---|---|---|"]
    for est, rs in sorted(by_est.items()):
        md.append(f"| {est} | {rate(rs)} | " + " | ".join(
            rate([r for r in rs if where(r) == w]) for w in ("flyable", "reference", "camera")) + " |")
    md += ["", "Flyable runs the harness did not land:", ""]
    misses = [r for r in rows if where(r) == "flyable" and r["outcome"] != landed]
    md += [f"- {r.get('estimator.kind')}: " + ", ".join(f"{k}={r[k]}" for k in keys) +
           f": {r['outcome']} ({r.get('outcome_reason', '')})" for r in misses] or ["- none"]
    text = "\n".join(md) + "\n"
    write_text_atomic(sweep_dir / "reference.md", text)
    return text


#: sweep keys that do not change what the true-state reference flies (it has no camera,
#: estimator, controller or excitation of the run's)
_NOT_FLOWN = ("estimator.", "controller.", "excitation.", "camera", "detector.", "measurement.", "faults.")


def plan_reference(sweep_file, extra=()) -> tuple[list[dict], str]:
    """The true-state reference at every distinct point of a sweep file's plan (the grid's
    estimator arms share a point), each with the point's own seed (its turbulence), and the
    rate it lands with its Wilson interval. ``extra``: overrides applied on top
    (``["plant.power=idle"]`` flies the same points power-off).

    Returns ``(rows, text)``: one row per point (its flown overrides, outcome, contact x and
    sink) and a one-paragraph summary."""
    from harness.sweep.execute import plan_sweep

    plan = plan_sweep(sweep_file)
    seen, rows = set(), []
    for point in plan.points:
        flown = {k: v for k, v in point.overrides.items() if not k.startswith(_NOT_FLOWN)}
        key = (json.dumps(flown, sort_keys=True, default=str), point.seed)
        if key in seen:
            continue
        seen.add(key)
        overrides = [(k.split("."), v) for k, v in flown.items()] + [(["seed"], point.seed), *extra]
        try:
            ref = track(overrides)
        except Exception as exc:          # a point the plant cannot start (no trim): said, counted
            ref = {"outcome": "no_start", "outcome_reason": f"{type(exc).__name__}: {exc}"}
        rows.append({"run_id": point.run_id, "seed": point.seed, **{k: json.dumps(v) if isinstance(v, dict) else v
                                                                       for k, v in flown.items()},
                     "reference_outcome": ref["outcome"], "reference_x_m": ref.get("x_m"),
                     "reference_sink_mps": ref.get("sink_mps"), "reason": ref.get("outcome_reason", "")})
    landed = sum(r["reference_outcome"] == str(Outcome.LANDED) for r in rows)
    text = (f"True-state reference over `{plan.name}` ({' '.join(map(str, extra)) or 'as the sweep says'}): "
            f"landed at {rate_text(landed, len(rows))} of its {len(rows)} points; outcomes "
            + ", ".join(f"{o} {n}" for o, n in sorted(Counter(r["reference_outcome"] for r in rows).items())))
    return rows, text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="what", required=True)
    g = sub.add_parser("glide")
    g.add_argument("weight_lb", type=float)
    g.add_argument("headwind_mps", type=float)
    g.add_argument("airspeeds", type=float, nargs="*", default=[30, 33, 36, 40])
    t = sub.add_parser("track")
    t.add_argument("overrides", nargs="*")
    e = sub.add_parser("envelope")
    e.add_argument("sweep_dir", type=Path)
    p = sub.add_parser("plan", help="the reference at every point of a sweep file (no sweep flown)")
    p.add_argument("sweep_file", type=Path)
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--out", type=Path, help="write the points' rows here (CSV)")
    args = ap.parse_args(argv)
    if args.what == "plan":
        rows, text = plan_reference(args.sweep_file, args.set)
        if args.out is not None:
            from harness.runfolder.storage import write_csv_atomic

            write_csv_atomic(args.out, rows)
        print(text)
        return 0
    if args.what == "glide":
        for r in glide(args.weight_lb, args.headwind_mps, args.airspeeds):
            print(f"TRUE STATE: V {r['airspeed_mps']:.2f} m/s, sink {r['sink_mps']:.2f} m/s, air L/D "
                  f"{r['air_ratio']:.2f}, ground ratio {r['ground_ratio']:.2f} (1:9 needs 9)")
    elif args.what == "envelope":
        print(envelope(args.sweep_dir), end="")
    else:
        r = track(args.overrides)
        print(f"TRUE STATE {' '.join(args.overrides) or 'headwind5'}: {r}")
    return 0
