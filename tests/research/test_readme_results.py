"""The README's results table is what the committed files say (scripts/readme_results.py
writes it; make report re-flies the files and rewrites it)."""

from __future__ import annotations

from research.readme_results import block_of, table
from testpaths import ROOT


def test_the_readme_s_results_are_the_committed_files():
    assert block_of((ROOT / "README.md").read_text()) == table(), "run: python scripts/readme_results.py"


def test_the_table_reads_every_number_from_a_file(monkeypatch):
    """A different committed number gives a different table (the table is not typed)."""
    import research.readme_results as rr

    real = rr._summary

    def shifted(name):
        s = real(name)
        if name == "headwind5":
            s = {**s, "touchdown_sink_mps": s["touchdown_sink_mps"] + 0.01}
        return s

    monkeypatch.setattr(rr, "_summary", shifted)
    assert table() != block_of((ROOT / "README.md").read_text())


def test_the_landing_page_s_attribution_table_is_the_committed_studies():
    from research.readme_results import DOC_END, DOC_START, attribution_table

    page = (ROOT / "docs" / "landing.md").read_text()
    assert block_of(page, DOC_START, DOC_END) == attribution_table(), "run: python scripts/readme_results.py"
