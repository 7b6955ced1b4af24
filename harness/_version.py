"""The harness's version (a leaf module: provenance reads it without importing the package)."""

__version__ = "0.3.0"
