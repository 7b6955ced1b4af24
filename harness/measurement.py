"""Measurement model (§V): from a detection to bounds on the estimator's signals.

Signals (see the README for the derivation):

* ``y1 = theta_p - theta`` [rad], from the runway beginning's vertical angle (eq. 12);
* ``y2 = theta`` [rad], from width ratios (eq. 13, exact pinhole form);
* ``z`` [px], the width signal of eq. (14).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class OutputIntervals:
    """Sound bounds on the estimator's outputs for one frame."""

    y1_lo: float
    y1_hi: float
    y2_lo: float
    y2_hi: float
    z_lo: float
    z_hi: float


@dataclass(frozen=True)
class OutputTruth:
    """The true, unquantized outputs for one frame (oracle estimator, checks)."""

    y1: float
    y2: float
    z: float
