"""Write the no-ground-effect variant of a stock JSBSim airframe into ``aircraft/jsbsim/``.

``plant.ground_effect: false`` flies ``aircraft/jsbsim/<model>-noge/<model>-noge.xml``:
the stock file with the ground-effect tables set to 1
(:func:`harness.plants.jsbsim.without_ground_effect`); a test keeps the shipped
file equal to what this writes.

Usage: python scripts/make_no_ground_effect.py [MODEL]   (default c172p)
"""

from __future__ import annotations

import argparse
from pathlib import Path

from harness.runfolder.storage import write_text_atomic
from harness.plants.jsbsim import NO_GROUND_EFFECT_SUFFIX, jsbsim_version, stock_model_xml, without_ground_effect
from harness.resources import data_dir


def variant_path(model: str) -> Path:
    """Where the harness keeps ``model``'s no-ground-effect variant."""
    name = model + NO_GROUND_EFFECT_SUFFIX
    return data_dir("aircraft") / "jsbsim" / name / f"{name}.xml"


def variant_text(model: str) -> str:
    """The variant's file text, from the stock file of the installed jsbsim."""
    head, sep, rest = without_ground_effect(stock_model_xml(model).read_text()).partition("\n")
    note = (f"<!-- Written by scripts/make_no_ground_effect.py from JSBSim {jsbsim_version()}'s {model}.xml: "
            "the ground-effect tables (kCLge, kCDge) set to 1; nothing else changed. -->")
    return head + sep + note + "\n" + rest


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model", nargs="?", default="c172p", help="stock JSBSim model (default c172p)")
    args = ap.parse_args(argv)
    path = variant_path(args.model)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, variant_text(args.model))
    print(f"wrote {path}")
    return 0
