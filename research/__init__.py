"""Benchmarks, tables and the report: the entry points of scripts/ (``python scripts/NAME.py``).

Research code, not the product: a top-level package beside ``harness/``, outside the wheel.
It sits above the harness (``research -> harness``); the harness never imports it. Each
module has one front door, its ``scripts/NAME.py``.
"""
