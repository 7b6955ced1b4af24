"""Sweep figures and report.md (harness/sweep/figures.py): heatmaps
that never pool over a hidden axis, labels in words, Wilson intervals, the
sampled sweep's rate and scatter figures, vector formats.

Rows are made up from the plan (no runs) except in the one test that goes
through ``sweep`` with a fake run function.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import pytest

import sweep_fakes
from harness.cli import main
from harness.errors import ScenarioError
from harness.sweep import execute as sw
from harness.sweep import figures as sf

from testpaths import ROOT
SMOKE = ROOT / "scenarios" / "smoke-paper-mpc.yaml"

#: headwind x width, with weight as a third axis the map does not show
HIDDEN = """\
name: hidden
grid:
  wind.headwind_mps: [0.0, 5.0]
  camera: [{width_px: 320, height_px: 240}, {width_px: 640, height_px: 480}]
  weight_lb: [2200.0, 2550.0]
  estimator.kind: [quantized, oracle]
"""


def write_sweep(tmp_path, body: str, name: str = "sweep.yaml") -> Path:
    p = tmp_path / name
    p.write_text(f"base: {SMOKE}\n" + textwrap.dedent(body))
    return p


def made_up_rows(plan, outcome=None, gs=None) -> list[dict]:
    """A row per point: outcome and glide-slope error as functions of the point."""
    outcome = outcome or (lambda p: "landed")
    gs = gs or (lambda p: 0.5)
    return [{"run_id": p.run_id, "status": "ok", "outcome": outcome(p), "gs_error_rms_deg": gs(p), "error": ""}
            for p in plan.points]


def texts(fig) -> list[str]:
    out = [t.get_text() for t in fig.texts]
    if fig._suptitle is not None:
        out.append(fig._suptitle.get_text())
    for ax in fig.axes:
        out += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()] + [t.get_text() for t in ax.texts]
    return out


def test_wilson_interval_known_values():
    # statsmodels' proportion_confint(k, n, method="wilson") gives the same
    for (k, n), (lo, hi) in {(0, 10): (0.0, 0.2775), (5, 10): (0.2366, 0.7634), (8, 10): (0.4902, 0.9433),
                             (1, 1): (0.2065, 1.0)}.items():
        got = sf.wilson_interval(k, n)
        assert got == pytest.approx((lo, hi), abs=5e-5), (k, n, got)
    assert all(math.isnan(v) for v in sf.wilson_interval(0, 0))


def test_labels_are_words_with_units():
    assert sf.label("wind.headwind_mps") == "headwind [m/s]"
    assert sf.label("start.distance_m") == "start distance [m]"
    assert sf.label("controller.engage_s") == "controller.engage_s [s]"  # key path and its unit
    assert sf.label("plugin.option") == "plugin.option"


def test_a_hidden_axis_gets_panels_and_each_cell_one_run(tmp_path):
    plan = sw.plan_sweep(write_sweep(tmp_path, HIDDEN))
    x, y, panel = sw.choose_heatmap_axes(plan)
    assert (x, y) == ("wind.headwind_mps", "camera.width_px")
    layout = sf.heatmap_layout(plan, x, y, panel)
    # height follows width (no panel); weight and estimator would be pooled: panels
    assert layout == {"panels": ["estimator.kind", "weight_lb"], "pooled": [], "sampled": False}
    rows = made_up_rows(plan, gs=lambda p: p.resolved["weight_lb"] / 1000)
    figs = dict(sf.heatmap_figures(plan, rows, x, y, panel))
    fig = figs["gs_error_rms_deg"]
    heat_axes = [ax for ax in fig.axes if ax.get_title()]
    assert len(heat_axes) == 4
    words = texts(fig)
    assert "estimator: oracle, weight [lb]: 2550" in words
    assert "headwind [m/s]" in words and "image width [px]" in words
    assert "2.55\nn=1" in words and "2.20\nn=1" in words  # never their 2.375 mean
    assert not any("pooled" in t for t in words)
    colourbar = [ax for ax in fig.axes if not ax.get_title() and ax.get_ylabel()]
    assert [ax.get_ylabel() for ax in colourbar] == ["glide-slope error, rms [deg]"]
    assert "landing rate (landed / runs)" in texts(figs["success_rate"])


def test_a_heatmap_that_must_pool_names_what_it_pools(tmp_path):
    plan = sw.plan_sweep(write_sweep(tmp_path, HIDDEN + "  seed: [1, 2]\n"))
    x, y, panel = sw.choose_heatmap_axes(plan)
    layout = sf.heatmap_layout(plan, x, y, panel, max_panels=2)
    assert layout["panels"] == ["estimator.kind"]
    assert layout["pooled"] == ["weight_lb", "seed"]
    assert sf.pooled_text(plan, layout) == "pooled over seeds; weight [lb]"
    fig = dict(sf.heatmap_figures(plan, made_up_rows(plan), x, y, panel, max_panels=2))["success_rate"]
    assert any("pooled over seeds; weight [lb]" in t for t in texts(fig))
    assert "1.00\nn=4" in texts(fig)
    # the report's per-cell table says the same
    out = tmp_path / "out"
    out.mkdir()
    sf.write_report(plan, made_up_rows(plan), out)
    report = (out / "report.md").read_text()
    assert "Each cell is pooled over seeds; weight [lb]." not in report  # the default layout has room for panels
    assert "| estimator | weight [lb] | image width [px] | headwind [m/s] | runs |" in report
    assert "| oracle | 2200 | 320 | 0 | 2 | 0 | 2 | 1.00 | [0.34, 1.00] | 0.500 |" in report


def test_a_sampled_sweep_names_its_sampled_keys_as_pooled(tmp_path):
    plan = sw.plan_sweep(write_sweep(tmp_path, """\
        grid:
          wind.headwind_mps: [0.0, 5.0]
          start.distance_m: [150.0, 250.0]
        samples: {n: 3, ranges: {weight_lb: [1900, 2550]}}
        """))
    axes = sw.choose_heatmap_axes(plan)
    assert axes[:2] == ("wind.headwind_mps", "start.distance_m")
    layout = sf.heatmap_layout(plan, *axes)
    assert layout["sampled"] and sf.pooled_text(plan, layout) == "pooled over the sampled weight [lb]"
    # a sampled sweep whose grid varies fewer than two numeric keys has no heatmap
    envelope = sw.plan_sweep(ROOT / "scenarios" / "sweeps" / "envelope.yaml")
    assert sw.choose_heatmap_axes(envelope) is None


def test_sampled_figures_and_report_give_rates_with_intervals_per_estimator(tmp_path):
    plan = sw.plan_sweep(write_sweep(tmp_path, """\
        grid:
          estimator.kind: [quantized, oracle]
        samples:
          n: 24
          method: lhs
          ranges:
            wind.headwind_mps: [-2.5, 7.5]
            weight_lb: [1900, 2550]
          choices:
            camera: [{width_px: 320, height_px: 240}, {width_px: 640, height_px: 480}]
        """))

    def outcome(p):  # the headwind decides; the weight does not
        if p.resolved["estimator"]["kind"] == "oracle":
            return "landed"
        return "landed" if p.resolved["wind"]["headwind_mps"] > 2.5 else "undershoot"

    rows = made_up_rows(plan, outcome)
    rows[0].update(status="failed", outcome="", error="RuntimeError: boom")
    rows[1]["interval_violations"], rows[2]["interval_violations"] = 7, 0
    rows[3]["interval_violations"] = 5
    scores = sf.influence(plan, rows)
    assert max(scores, key=scores.get) == "wind.headwind_mps"
    out = tmp_path / "out"
    out.mkdir()
    written = sf.write_figures(plan, rows, out, formats=("svg",))
    assert {p.name for p in written} == {"rate_by_key.png", "rate_by_key.svg", "scatter_outcomes.png",
                                         "scatter_outcomes.svg"}
    assert all(p.stat().st_size > 5000 for p in written)
    sf.write_report(plan, rows, out)
    report = (out / "report.md").read_text()
    n_quantized_landed = sum(r["outcome"] == "landed" for r, p in zip(rows, plan.points)
                             if p.resolved["estimator"]["kind"] == "quantized")
    lo, hi = sf.wilson_interval(n_quantized_landed, 24)
    assert f"| quantized | 24 | {n_quantized_landed}/24 = {n_quantized_landed / 24:.2f} [{lo:.2f}, {hi:.2f}] |" \
        in report
    assert "| oracle | 24 | 24/24 = 1.00 [0.86, 1.00] |" in report
    assert "failed (run error)" in report and "RuntimeError: boom" in report
    assert "must be 0): 12 frames in 2 runs" in report
    assert "![landing rate against each sampled key](rate_by_key.png)" in report
    assert "| headwind [m/s] | [-2.5, 0.8333) | 8/8 = 1.00 [0.68, 1.00] | 0/8 = 0.00 [0.00, 0.32] |" in report
    assert "| headwind [m/s] | [4.167, 7.5] |" in report  # bins of the range, the last one closed
    assert "## Heatmaps" not in report


def test_sweep_writes_vector_figures_on_request(tmp_path, capsys):
    f = write_sweep(tmp_path, "grid:\n  wind.headwind_mps: [0.0, 5.0]\n  camera.width_px: [320, 640]\n")
    out = tmp_path / "out"
    res = sw.sweep(f, out, workers=2, run_fn=sweep_fakes.fake_run, progress=False, formats=["pdf,svg"])
    names = {p.name for p in res.figures}
    assert names == {f"heatmap_{m}.{ext}" for m in ("success_rate", "gs_error_rms_deg")
                     for ext in ("png", "pdf", "svg")}
    assert (out / "heatmap_success_rate.pdf").read_bytes().startswith(b"%PDF")
    assert b"<svg" in (out / "heatmap_success_rate.svg").read_bytes()[:2000]
    assert sw.check_formats(["pdf", "svg,png"]) == ("pdf", "svg")
    with pytest.raises(ScenarioError, match=r"--format: 'tiff' is not a figure format"):
        sw.check_formats("tiff")
    assert main(["sweep", str(f), "--out", str(tmp_path / "o2"), "--format", "tiff", "--quiet"]) == 2
    assert "--format: 'tiff'" in capsys.readouterr().err
    assert not (tmp_path / "o2").exists()


def test_make_report_envelope_section_from_the_sweeps_rows():
    from types import SimpleNamespace

    from research import make_report

    assert ("envelope" in dict(make_report.SWEEPS))
    plan = sw.plan_sweep(ROOT / "scenarios" / "sweeps" / "envelope.yaml")
    rows = made_up_rows(plan, lambda p: "landed" if p.resolved["start"]["distance_m"] < 800 else "timeout")
    lines = make_report.envelope_lines(SimpleNamespace(rows=rows))
    text = "\n".join(lines)
    assert "| estimator | runs | landed |" in text
    assert "| oracle | 100 |" in text and "| quantized | 100 |" in text
    assert "![landing rate against each sampled key](report/sweeps/envelope/rate_by_key.png)" in text
    assert "| start distance [m] |" in text.split("| sampled key | influence |")[1].splitlines()[2]


def test_wilson_interval_contains_the_rate_exactly_at_the_ends():
    """A rate of 0 or 1 had its interval end 1e-17 past it, and the error bars of
    rate_by_key.png came out negative (matplotlib refused: the figures were lost)."""
    from harness.sweep.figures import wilson_interval

    for n in range(1, 60):
        assert wilson_interval(0, n)[0] == 0.0 and wilson_interval(n, n)[1] == 1.0
        for k in range(n + 1):
            lo, hi = wilson_interval(k, n)
            assert lo <= k / n <= hi
