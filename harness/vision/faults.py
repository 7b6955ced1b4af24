"""Image-level fault injection (the scenario's ``faults:`` section).

Everything is off by default. The injector draws from its own generator,
seeded from the scenario's seed, so a faulty run is as reproducible as a
clean one. Each fault is counted per frame in :meth:`FaultInjector.counts`.

Faults
------
dropout
    the camera delivers an empty frame (background only) with probability
    ``dropout_prob``; each dropout lasts ``dropout_burst_frames`` frames.
duplicate
    the previous frame is delivered again (a stale frame), with probability
    ``duplicate_prob``.
salt
    each pixel is lit to the runway's grey level with probability ``salt_prob``.
noise
    additive Gaussian noise of ``noise_sigma`` grey levels, rounded and clipped.
blur
    Gaussian blur of standard deviation ``blur_px``.
occlusion
    a band covering ``occlusion_fraction`` of the image width (from the left)
    is painted with the background level (an object in front of the lens).
"""

from __future__ import annotations

import cv2
import numpy as np

from dataclasses import dataclass

from harness.config import RunwayConfig
from harness.settings import Settings, setting


@dataclass(frozen=True)
class FaultsConfig(Settings):
    """Image faults; everything off by default."""

    dropout_prob: float = setting(0.0, lo=0, hi=1, doc="probability that a dropout starts at a frame")
    dropout_burst_frames: int = setting(1, unit="frames", lo=1, hi=10000, doc="frames each dropout lasts")
    salt_prob: float = setting(0.0, lo=0, hi=1, doc="probability that a pixel is lit to the runway level")
    noise_sigma: float = setting(0.0, unit="grey levels", lo=0, hi=255, doc="additive Gaussian noise")
    blur_px: float = setting(0.0, unit="px", lo=0, hi=50, doc="Gaussian blur sigma")
    occlusion_fraction: float = setting(0.0, lo=0, hi=1, doc="share of the image width covered from the left")
    duplicate_prob: float = setting(0.0, lo=0, hi=1, doc="probability that the previous frame is delivered again")
    robust_detector: bool = setting(
        False, doc="detector robust mode (nearest-level classification, salt filter, margins widened by "
                   "max(1, ceil(2 blur_px)) px): containment measured, not proven; off = strict mode")

    @property
    def any_active(self) -> bool:
        """True when any fault corrupts frames."""
        return any(getattr(self, k) for k in ("dropout_prob", "salt_prob", "noise_sigma", "blur_px",
                                              "occlusion_fraction", "duplicate_prob"))


class FaultInjector:
    """Corrupts camera frames as the scenario's ``faults`` section says."""

    def __init__(self, cfg: FaultsConfig, seed: int, runway: RunwayConfig | None = None):
        self.cfg = cfg
        self.runway = runway or RunwayConfig()
        self.rng = np.random.default_rng([int(seed), 0xFA17])
        self._burst_left = 0
        self._previous = None
        self._previous_k = -1
        self._counts = {"dropout": 0, "duplicate": 0, "salt": 0, "noise": 0, "blur": 0, "occlusion": 0}

    def deliver(self, k: int, image: np.ndarray) -> tuple[np.ndarray, int]:
        """The frame delivered at frame ``k`` and the frame index it was taken at.

        Cameras stamp their frames; a frame delivered twice carries its old
        stamp, which is how the loop recognizes it (identical pixels alone
        would not do: far from the runway consecutive frames can be identical).
        """
        before = self._counts["duplicate"]
        out = self.corrupt(k, image)
        if self._counts["duplicate"] > before:
            return out, self._previous_k
        self._previous_k = k
        return out, k

    def corrupt(self, k: int, image: np.ndarray) -> np.ndarray:
        """The frame the detector sees in place of ``image`` (never modified in place)."""
        cfg = self.cfg
        out = image
        # Draw every random number every frame so that switching one fault on
        # does not change the draws of another.
        u_drop, u_dup = self.rng.random(2)
        if self._burst_left == 0 and cfg.dropout_prob and u_drop < cfg.dropout_prob:
            self._burst_left = cfg.dropout_burst_frames
        if self._burst_left > 0:
            self._burst_left -= 1
            self._counts["dropout"] += 1
            out = np.full_like(image, self.runway.background_level)
        elif cfg.duplicate_prob and self._previous is not None and u_dup < cfg.duplicate_prob:
            # the previously delivered frame, exactly, delivered again
            self._counts["duplicate"] += 1
            self._advance_noise(out.shape)
            return self._previous.copy()
        else:
            out = image.copy()
        out = self._degrade(out)
        self._previous = out
        return out

    def _advance_noise(self, shape):
        # keep the random stream aligned whether or not a frame was duplicated
        if self.cfg.noise_sigma:
            self.rng.normal(0.0, self.cfg.noise_sigma, shape)
        if self.cfg.salt_prob:
            self.rng.random(shape)

    def _degrade(self, out: np.ndarray) -> np.ndarray:
        cfg = self.cfg
        if cfg.occlusion_fraction:
            cols = int(round(cfg.occlusion_fraction * out.shape[1]))
            out[:, :cols] = self.runway.background_level
            self._counts["occlusion"] += 1
        if cfg.blur_px:
            out = cv2.GaussianBlur(out, (0, 0), cfg.blur_px)
            self._counts["blur"] += 1
        if cfg.noise_sigma:
            noisy = out.astype(np.float32) + self.rng.normal(0.0, cfg.noise_sigma, out.shape).astype(np.float32)
            out = np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
            self._counts["noise"] += 1
        if cfg.salt_prob:
            mask = self.rng.random(out.shape) < cfg.salt_prob
            out[mask] = self.runway.runway_level
            self._counts["salt"] += 1
        return out

    def counts(self) -> dict:
        """Frames affected by each fault so far."""
        return dict(self._counts)
