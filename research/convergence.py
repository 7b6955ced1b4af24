"""Convergence of the alternating estimator (§III, Prop. 3.1/3.2) on recorded data.

One closed-loop run is flown (default ``scenarios/linear-headwind5.yaml``: the
linear plant, so the parameters' truth is known) and its CG-referenced
intervals and elevator commands are recorded frame by frame. The estimator is
then replayed on exactly those inputs with 1, 2, 3, 5 and 10 iterations per
frame (the trajectory is the recorded one, so the runs differ only in how far
each frame's minimization goes). Per frame it logs the cost ``f`` and the
stationarity residuals of the critical-point conditions:

* eq. (6), parameters: ``||grad_a f||`` in the offset form the estimator
  iterates in (``t_f``'s lower bound projected out when active);
* eq. (7), outputs: the norm of the projected gradient
  ``Y - clip(Y - grad_Y f, lo, hi)`` (zero exactly at a critical point of the
  box-constrained QP); for the basic estimator, whose outputs are fixed at the
  interval centres, only eq. (6) applies.

After the last frame the replay with the shipped iterations keeps alternating
on the final batch until ``f`` stops decreasing (relative change below 1e-12,
at most ``--to-convergence`` alternations): what running the final batch to
convergence changes in ``f`` and in the parameter errors.

The replay reads the estimator's internal state (its stored outputs and
bounds, layout and weights) through private attributes: it is a diagnostic
of :mod:`harness.estimation.estimator`, which it does not change.

Usage: python scripts/convergence.py [--scenario linear-headwind5] [--set KEY=VALUE ...]
       [--iterations 1 2 3 5 10] [--to-convergence 500] [--out DIR]
(``DIR/convergence.md``, ``.csv`` per frame, ``.png`` the residuals against time)
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from harness.config import PARAM_KEYS, ModelParams
from harness.estimation import model as M
from harness.estimation.estimator import standalone
from harness.runfolder.storage import write_text_atomic

ITERATIONS = (1, 2, 3, 5, 10)
#: relative decrease of f below which the final batch counts as converged
F_RTOL = 1e-12


class InputRecorder:
    """Loop observer: every frame's CG-referenced intervals and the elevator applied after it."""

    def __init__(self):
        self.frames: list[tuple[int, object, float]] = []

    def on_frame(self, frame) -> None:
        self.frames.append((frame.k, frame.outputs, math.radians(frame.elevator_deg)))


def stationarity(est) -> dict:
    """``f``, ``||grad_a f||`` (eq. 6) and the projected-gradient norm over Y (eq. 7) at the estimate."""
    b, n = est._b, est._store.n
    Y = est._store.Y[:n]
    lay, u, tau, w = est._layout(), est._u, est.tau, est._weights
    res = M.residuals(b, Y, lay, u, tau, w, offsets=True)
    g_a = 2.0 * M.jacobian_a(b, Y, lay, u, tau, w, offsets=True).T @ res
    if b[M.I_TF] <= est._t_f_lower() * (1 + 1e-12) and g_a[M.I_TF] > 0:
        g_a[M.I_TF] = 0.0  # on t_f's lower bound: only moving up is feasible
    out = {"f": float(res @ res), "grad_a": float(np.linalg.norm(g_a)), "pgrad_y": float("nan")}
    if est.alternating:
        Q, _ = M.linear_form(b, lay, u, tau, w, offsets=True)
        g_y = 2.0 * (Q.T @ res)
        y = Y.ravel()
        lo, hi = est._store.lo[:n].ravel(), est._store.hi[:n].ravel()
        out["pgrad_y"] = float(np.linalg.norm(y - np.clip(y - g_y, lo, hi)))
    return out


def estimate_params(est) -> ModelParams:
    """The estimator's current parameters (its offset form mapped back, as it reports them)."""
    return ModelParams.from_array(M.from_offset_form(est._b, fallback=est._a_out))


def param_errors(params: ModelParams, true: ModelParams | None) -> dict:
    """|est - true| / |true| per parameter (empty without a truth)."""
    if true is None:
        return {}
    return {k: abs(getattr(params, k) - getattr(true, k)) / abs(getattr(true, k)) for k in PARAM_KEYS}


@dataclass
class Replay:
    """One replay: per-frame diagnostics and the final estimate."""

    kind: str
    iterations: int
    rows: list[dict] = field(default_factory=list)
    final: dict = field(default_factory=dict)
    converged: dict = field(default_factory=dict)


def replay(inputs, kind: str, iterations: int, frame_period_s: float, start_s: float, settings: dict,
           true: ModelParams | None, to_convergence: int = 0) -> Replay:
    """The estimator ``kind`` on recorded ``inputs`` (:class:`InputRecorder` frames)."""
    est = standalone(kind, frame_period_s, start_s, **{**settings, "iterations": iterations})
    out = Replay(kind, iterations)
    u_prev = 0.0
    for k, outputs, u_rad in inputs:
        e = est.step(k, outputs, u_prev)
        u_prev = u_rad
        if e.ok and outputs is not None:
            out.rows.append({"k": k, **stationarity(est)})
    final = estimate_params(est)
    out.final = {**stationarity(est), "errors": param_errors(final, true), "params": final}
    if to_convergence and est.alternating:
        f_prev, n = out.final["f"], 0
        for n in range(1, to_convergence + 1):
            est._steps.a_step()
            est._steps.y_step()
            f = est.cost()
            if f_prev - f <= F_RTOL * max(f_prev, 1e-300):
                break
            f_prev = f
        conv = estimate_params(est)
        out.converged = {**stationarity(est), "errors": param_errors(conv, true), "params": conv, "alternations": n}
    return out


def fly_and_record(scenario):
    """Fly ``scenario`` once (nothing written); its recorded inputs and summary."""
    from harness.flight.runner import fly_scenario

    rec = InputRecorder()
    result = fly_scenario(scenario, observers=[rec])
    return rec.frames, result.summary


def _e(errors: dict, key: str) -> str:
    v = errors.get(key)
    return "–" if v is None or not math.isfinite(v) else f"{100 * v:.1f} %"


def _g(v: float) -> str:
    return "–" if not math.isfinite(v) else f"{v:.3g}"


def report(scenario, iterations=ITERATIONS, to_convergence: int = 500, kinds=("quantized", "basic")) -> tuple[str, list]:
    """The markdown tables and every replay, for ``scenario``."""
    inputs, summary = fly_and_record(scenario)
    true = ModelParams(**summary["true_params"]) if summary.get("true_params") else None
    cfg = scenario.estimator
    settings = {k: v for k, v in vars(cfg.settings).items() if k != "iterations"}
    replays = []
    for kind in kinds:
        for n in (iterations if kind == "quantized" else (1,)):
            replays.append(replay(inputs, kind, n, scenario.frame_period_s, cfg.start_s, settings, true,
                                  to_convergence if (kind == "quantized" and n == cfg.settings.iterations) else 0))
    keys = ("C_v_to_v", "C_theta_to_v", "theta_0", "C_de_to_q")
    head = ["estimator", "iterations / frame", "final f", "||grad_a f||", "||proj grad_Y f||",
            "median ||grad_a f|| / f over frames"] + [f"error {k}" for k in keys]
    lines = [f"Recorded run: `{scenario.name}` (seed {scenario.seed}, outcome {summary.get('outcome')}), "
             f"{len(inputs)} frames; replayed with the same intervals and elevator.", "",
             "| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]

    def line(r: Replay, d: dict, label: str) -> str:
        rel = [row["grad_a"] / row["f"] for row in r.rows if row["f"] > 0]
        cells = [r.kind, label, _g(d["f"]), _g(d["grad_a"]), _g(d["pgrad_y"]),
                 _g(float(np.median(rel))) if rel and label[0].isdigit() else "",
                 *[_e(d["errors"], k) for k in keys]]
        return "| " + " | ".join(cells) + " |"

    for r in replays:
        lines.append(line(r, r.final, str(r.iterations)))
        if r.converged:
            lines.append(line(r, r.converged, f"then {r.converged['alternations']} alternations on the final batch"))
    lines += ["", "f: the cost of eq. (4) (weighted as configured) at the estimate; ||grad_a f||: eq. (6)'s "
              "residual in the offset form; ||proj grad_Y f||: eq. (7)'s, the projected gradient over the "
              "outputs in their intervals (basic: outputs fixed, not applicable)."]
    return "\n".join(lines) + "\n", replays


def write_csv(path: Path, replays) -> None:
    """Per-frame diagnostics of every replay, one row per (replay, frame)."""
    rows = ["estimator,iterations,k,f,grad_a,pgrad_y"]
    for r in replays:
        rows += [f"{r.kind},{r.iterations},{d['k']},{d['f']!r},{d['grad_a']!r},{d['pgrad_y']!r}" for d in r.rows]
    write_text_atomic(path, "\n".join(rows) + "\n")


def write_figure(path: Path, replays, frame_period_s: float) -> None:
    """f, eq. (6)'s and eq. (7)'s residuals against time, one line per replay (log scale)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 7.5))
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 1, sharex=True)
    for r in replays:
        t = [d["k"] * frame_period_s for d in r.rows]
        label = f"{r.kind}, {r.iterations} / frame"
        for ax, key in zip(axes, ("f", "grad_a", "pgrad_y")):
            v = [d[key] for d in r.rows]
            if any(math.isfinite(x) and x > 0 for x in v):
                ax.semilogy(t, v, lw=1.0, label=label)
    for ax, name in zip(axes, ("f (eq. 4)", "||grad_a f|| (eq. 6)", "||proj grad_Y f|| (eq. 7)")):
        ax.set_ylabel(name)
        ax.grid(True, which="major", alpha=0.3)
    axes[0].legend(fontsize=7, ncol=2)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None) -> int:
    from harness.scenario.loader import load_scenario, scenario_path

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default="linear-headwind5", help="shipped name or path (default linear-headwind5)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE", help="scenario override")
    ap.add_argument("--iterations", type=int, nargs="+", default=list(ITERATIONS))
    ap.add_argument("--to-convergence", type=int, default=500, help="most alternations on the final batch")
    ap.add_argument("--out", help="folder for convergence.md and convergence.csv")
    args = ap.parse_args(argv)
    s = load_scenario(scenario_path(args.scenario), args.set)
    text, replays = report(s, tuple(args.iterations), args.to_convergence)
    print(text)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        write_text_atomic(out / "convergence.md", text)
        write_csv(out / "convergence.csv", replays)
        write_figure(out / "convergence.png", replays, s.frame_period_s)
    return 0
