"""Benchmarks, tables and the report: the entry points of scripts/ (``python scripts/NAME.py``).

They sit above the experiment layer (``reports -> experiment -> components``).
"""
