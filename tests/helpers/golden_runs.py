"""Golden runs compared by value, on any processor.

A golden run is a shipped scenario's ``timeseries.csv``, committed gzipped in
``tests/golden/`` with its outcome. A fresh run is flown with the plant *forced*
along the golden's commands: every component computes its own output from the
golden's history (the controller its command, the estimator its fit, the
detector its intervals), but the plant is stepped with the golden's command, not
the fresh one. Each column is then held to the golden within a tolerance stated
per column (:data:`TOLERANCES`), and the discrete columns and the outcome exactly.

Why forced: the closed loop amplifies a last-bit difference. Flown freely under
another BLAS kernel (``OPENBLAS_CORETYPE``, which rounds as another processor
would), ``linear-headwind5`` differs by 1e-16 of a column's range before the
estimator starts, by 1e-8 to 1e-6 once its QPs have run, and by whole pixels (10 %
of a column's range) after the first pixel that the difference moves across a
rasterization boundary, 2-4 s after the MPC engages. A free-running comparison can
therefore not tell rounding from a real change; forced, the differences stay at
the level each component itself produces, and a change of one gain moves its
component's column by orders of magnitude more (``test_golden.py`` shows it).

Regenerate after an intended change of results (and say why in the commit)::

    .venv/bin/python tests/helpers/golden_runs.py --write   # every golden run; or name them
"""

from __future__ import annotations

import argparse
import csv
import fnmatch
import gzip
import io
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GOLDEN_DIR = ROOT / "tests" / "golden"
#: the columns the quantized estimator drives: its fit, and everything computed from it
DRIVEN_BY_FIT = ("est_*", "*_est", "elevator_deg", "mpc_*", "flare_*")


@dataclass(frozen=True)
class Golden:
    """A shipped scenario held as a golden run.

    ``fits``: when not None, the columns in :data:`DRIVEN_BY_FIT` are compared only over
    the first ``fits`` frames of estimation (phase ``estimating``), the rest of the run's
    columns over every frame. The quantized estimator's alternating QPs are solved to
    Clarabel's tolerance and each fit starts from the last, so a rounding difference of
    1e-13 in its first fit grows to 1e-7 of its parameters ten fits later and to whole
    parameters by the flare (measured under three BLAS kernels): past its first fits its
    trajectory is the solver's, not the method's. The basic estimator's least squares are
    a contraction of their inputs, so ``smoke-basic`` holds the whole closed loop.
    """

    name: str
    fits: int | None = None
    #: the shipped scenario flown (default: ``name``) and its overrides
    scenario: str | None = None
    overrides: tuple[str, ...] = ()
    #: tolerances of this run that differ from :data:`TOLERANCES` (checked first)
    tolerances: tuple[tuple[str, "Tolerance"], ...] = ()

    @property
    def flown(self) -> str:
        return self.scenario or self.name


#: columns that must agree exactly (text, counters and flags)
EXACT = ("t", "phase", "k", "detected", "detect_reason", "mpc_ok")


@dataclass(frozen=True)
class Tolerance:
    """``|new - golden| <= abs + rel * max(|new|, |golden|)``, per cell."""

    abs: float
    rel: float

    def admits(self, a: float, b: float) -> bool:
        if math.isnan(a) or math.isnan(b):
            return math.isnan(a) and math.isnan(b)
        if math.isinf(a) or math.isinf(b):
            return a == b
        return abs(a - b) <= self.abs + self.rel * max(abs(a), abs(b))


#: per-column tolerances, first match wins (fnmatch patterns). Measured with the forced
#: replay of every golden run under other BLAS kernels (``OPENBLAS_CORETYPE`` Nehalem,
#: Sandybridge, Prescott; numpy without its AVX2 kernels and OpenCV without AVX changed no
#: byte): every difference is at most 1/100 of its tolerance, 1/30 for the paper MPC's command
#: near its elevator limit (its Golden's own tolerance; ``--measure`` prints the share used), and a 1 % change of a landing-MPC weight or 0.01 px more interval margin
#: moves its column by at least 50 tolerances (test_golden.py).
TOLERANCES: dict[str, Tolerance] = {
    # the plant's state and the truth: the same commands give the same physics
    "p[xz]_m": Tolerance(1e-9, 1e-12),
    "v[xz]_mps": Tolerance(1e-9, 1e-12),
    "airspeed_mps": Tolerance(1e-9, 1e-12),
    "py_m": Tolerance(1e-9, 1e-12),
    "*_true": Tolerance(1e-9, 1e-10),
    "*_rad": Tolerance(1e-12, 1e-10),
    "q_radps": Tolerance(1e-12, 1e-10),
    # the pixel intervals and the outputs bounded from them: the same image
    "*_lo": Tolerance(1e-9, 1e-10),
    "*_hi": Tolerance(1e-9, 1e-10),
    "h_*": Tolerance(1e-9, 1e-10),
    "theta_cam_*": Tolerance(1e-9, 1e-10),
    # the estimator: its fits are solved to Clarabel's tolerance (largest 1e-5 of a
    # parameter, 1e-8 of an output estimate)
    "est_*": Tolerance(1e-6, 1e-4),
    "*_est": Tolerance(1e-9, 1e-4),
    # the commands: the MPC's solution, to the solver's tolerance (largest 5e-8 deg; the
    # paper MPC's own, looser, in its Golden)
    "elevator_deg": Tolerance(1e-5, 1e-6),
    "mpc_*": Tolerance(1e-4, 1e-4),
    "flare_*": Tolerance(1e-6, 1e-4),
    "*": Tolerance(1e-6, 1e-4),
}


#: the shipped scenarios held as golden runs: the shipped default (landing MPC, flare,
#: JSBSim, quantized estimator) and the paper's first experiment (paper MPC, linear
#: plant), each also with the basic estimator (the whole closed loop to touchdown)
GOLDEN = {g.name: g for g in (
    Golden("smoke", fits=10),
    Golden("smoke-basic"),
    Golden("linear-headwind5", fits=10),
    # near its elevator limit the paper MPC's QP is nearly degenerate: its command there
    # is defined to 1.4e-4 deg by the solver's tolerance (measured), not to 5e-8
    Golden("linear-headwind5-basic", scenario="linear-headwind5", overrides=("estimator.kind=basic",),
           tolerances=(("elevator_deg", Tolerance(1.5e-2, 1e-6)),)),
)}


def tolerance_of(column: str, golden: "Golden | None" = None) -> Tolerance:
    """The tolerance of ``column``: ``golden``'s own, else the first match in :data:`TOLERANCES`."""
    for pattern, tol in (*(golden.tolerances if golden else ()), *TOLERANCES.items()):
        if fnmatch.fnmatchcase(column, pattern):
            return tol
    raise KeyError(column)  # unreachable: "*" matches every column


def golden_path(name: str) -> Path:
    return GOLDEN_DIR / f"{name}.timeseries.csv.gz"


def outcome_path(name: str) -> Path:
    return GOLDEN_DIR / f"{name}.outcome.json"


def read_rows(path: Path) -> list[dict[str, str]]:
    """A timeseries CSV (gzipped or not) as rows of text cells."""
    raw = path.read_bytes()
    if path.suffix == ".gz":
        raw = gzip.decompress(raw)
    return list(csv.DictReader(io.StringIO(raw.decode("utf-8"))))


def _number(cell: str) -> float | None:
    if cell == "":
        return float("nan")
    try:
        return float(cell)
    except ValueError:
        return None


@dataclass(frozen=True)
class Difference:
    """The largest difference of one column beyond its tolerance."""

    column: str
    row: int
    golden: str
    new: str
    tolerance: Tolerance | None
    cells: int

    def __str__(self) -> str:
        tol = "exact" if self.tolerance is None else f"abs {self.tolerance.abs:g} + rel {self.tolerance.rel:g}"
        return (f"{self.column}: {self.cells} cells differ; row {self.row}: golden {self.golden!r}, "
                f"new {self.new!r} ({tol})")


def compared_rows(golden: list[dict], column: str, spec: "Golden | None") -> int:
    """How many leading rows of ``column`` are compared (see :class:`Golden`)."""
    fits = spec.fits if spec is not None else None
    if fits is None or not any(fnmatch.fnmatchcase(column, p) for p in DRIVEN_BY_FIT):
        return len(golden)
    first = next((i for i, r in enumerate(golden) if r["phase"] == "estimating"), len(golden))
    return min(len(golden), first + fits)


def compare_rows(golden: list[dict], new: list[dict], spec: "Golden | None" = None) -> list[Difference | str]:
    """Every column of ``new`` held to ``golden``: an empty list when they agree.

    Discrete columns (:data:`EXACT`, and any cell that is not a number) must be equal;
    numbers within :func:`tolerance_of` their column; ``spec`` (a :class:`Golden`) adds
    its own tolerances and limits the columns its estimator drives to its first fits.
    """
    problems: list[Difference | str] = []
    if len(golden) != len(new):
        problems.append(f"{len(new)} rows, the golden run has {len(golden)}")
    g_cols = list(golden[0]) if golden else []
    n_cols = list(new[0]) if new else []
    if g_cols != n_cols:
        problems.append(f"columns differ: only golden {sorted(set(g_cols) - set(n_cols))}, "
                        f"only new {sorted(set(n_cols) - set(g_cols))}")
    for col in (c for c in g_cols if c in n_cols):
        tol = None if col in EXACT else tolerance_of(col, spec)
        bad, worst = 0, None
        n = compared_rows(golden, col, spec)
        for i, (gr, nr) in enumerate(zip(golden[:n], new[:n])):
            a, b = gr[col], nr[col]
            if a == b:
                continue
            fa, fb = _number(a), _number(b)
            if tol is not None and fa is not None and fb is not None and tol.admits(fa, fb):
                continue
            bad += 1
            excess = math.inf if fa is None or fb is None or tol is None else abs(fa - fb)
            if worst is None or excess > worst[0]:
                worst = (excess, i, a, b)
        if bad:
            problems.append(Difference(col, worst[1], worst[2], worst[3], tol, bad))
    return problems


def largest_differences(golden: list[dict], new: list[dict], spec: "Golden | None" = None) -> dict[str, float]:
    """Per numeric column, the largest ``|new - golden|`` over its compared rows (for measuring tolerances)."""
    out = {}
    for col in golden[0]:
        worst = 0.0
        n = compared_rows(golden, col, spec)
        for gr, nr in zip(golden[:n], new[:n]):
            fa, fb = _number(gr[col]), _number(nr.get(col, ""))
            if fa is None or fb is None or (math.isnan(fa) and math.isnan(fb)):
                continue
            worst = max(worst, math.inf if math.isnan(fa) != math.isnan(fb) else abs(fa - fb))
        out[col] = worst
    return out


def tolerance_used(golden: list[dict], new: list[dict], spec: "Golden | None" = None) -> dict[str, float]:
    """Per numeric column, the largest ``|new - golden| / (abs + rel * max(|new|, |golden|))``.

    1 is a cell at its tolerance; the tolerances are set for this to stay at or below 0.01
    under every kernel measured (:data:`TOLERANCES`).
    """
    out = {}
    for col in golden[0]:
        if col in EXACT:
            continue
        tol, worst = tolerance_of(col, spec), 0.0
        n = compared_rows(golden, col, spec)
        for gr, nr in zip(golden[:n], new[:n]):
            fa, fb = _number(gr[col]), _number(nr.get(col, ""))
            if fa is None or fb is None or (math.isnan(fa) and math.isnan(fb)) or fa == fb:
                continue
            used = abs(fa - fb) / (tol.abs + tol.rel * max(abs(fa), abs(fb)))
            worst = max(worst, used if math.isfinite(used) else math.inf)
        out[col] = worst
    return out


class ForcedPlant:
    """A plant stepped with a recorded command sequence, whatever it is asked for."""

    def __init__(self, plant, commands_deg: list[float]):
        self._plant = plant
        self._commands = commands_deg
        self._k = 0

    def reset(self, context):
        self._k = 0
        return self._plant.reset(context)

    def step(self, command):
        from harness.interfaces import Command, as_command

        u = self._commands[self._k]
        self._k += 1
        # the recorded elevator; the lateral axis as the run commands it
        return self._plant.step(Command(u, as_command(command).lateral))

    def __getattr__(self, name):
        return getattr(self._plant, name)


def fly_forced(scenario, commands_deg: list[float], overrides=()):
    """Fly ``scenario`` with its plant forced along ``commands_deg``; the run's rows as text cells."""
    import harness
    from harness.flight import runner
    from harness.runfolder.storage import format_value

    make = runner.make_component

    def forced(section, where=None):
        component = make(section, where)
        return ForcedPlant(component, commands_deg) if section.ROLE == "plant" else component

    runner.make_component = forced
    try:
        result = harness.run(harness.load_scenario(scenario, overrides=list(overrides)))
    finally:
        runner.make_component = make
    from harness.runfolder.storage import columns_of

    columns = columns_of(result.rows)
    return [{c: format_value(r.get(c)) for c in columns} for r in result.rows], result.summary


def commands_of(rows: list[dict]) -> list[float]:
    return [float(r["elevator_deg"]) for r in rows]


def write_golden(golden: Golden) -> None:
    """Fly ``golden`` freely and commit its timeseries and outcome as the golden run."""
    import harness
    from harness.runfolder.storage import write_bytes_atomic, write_text_atomic

    import shutil
    import tempfile

    name = golden.name
    tmp = Path(tempfile.mkdtemp(prefix=f"golden-{name}-"))
    try:
        scenario = harness.load_scenario(golden.flown, overrides=list(golden.overrides))
        result = harness.run(scenario, out=tmp / "run", figures=False)
        raw = (tmp / "run" / "timeseries.csv").read_bytes()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    write_bytes_atomic(golden_path(name), gzip.compress(raw, compresslevel=9, mtime=0))
    keep = {k: result.summary.get(k) for k in ("outcome", "first_contact", "frames", "interval_violations")}
    write_text_atomic(outcome_path(name), json.dumps(keep, indent=2, sort_keys=True) + "\n")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--write", action="store_true", help="fly the scenarios and overwrite their golden runs")
    p.add_argument("--measure", action="store_true",
                   help="fly each forced and print its largest difference per column against the golden")
    p.add_argument("names", nargs="*", default=list(GOLDEN))
    a = p.parse_args(argv)
    for name in a.names:
        if name not in GOLDEN:
            p.error(f"no golden run {name!r} (known: {', '.join(GOLDEN)})")
        if a.write:
            write_golden(GOLDEN[name])
            print(f"wrote {golden_path(name).relative_to(ROOT)}")
        if a.measure:
            golden = read_rows(golden_path(name))
            g = GOLDEN[name]
            new, _ = fly_forced(g.flown, commands_of(golden), g.overrides)
            print(json.dumps({"scenario": name, "largest": largest_differences(golden, new, g),
                              "used": tolerance_used(golden, new, g),
                              "problems": [str(d) for d in compare_rows(golden, new, g)]}))
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    sys.exit(main())
