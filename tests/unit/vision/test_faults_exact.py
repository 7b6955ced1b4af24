"""FaultInjector against an independent re-implementation of its documented draws.

The module docstring and :meth:`FaultInjector.corrupt` fix the random stream:
one generator seeded ``[seed, 0xFA17]``, two uniforms per frame (dropout start,
duplicate), then, for a frame that is not a dropout or duplicate, occlusion,
blur, noise (one normal per pixel) and salt (one uniform per pixel) in that
order; a duplicate advances the stream by the noise and salt draws it skips.
The reference below follows that text, not the code, and every delivered frame
must match it byte for byte (a reordered draw, a dropped guard or a changed
constant changes the pixels). Grey levels are not the defaults (0 / 255), so
that a fault painting the wrong level, or a level of 0 by accident, shows.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from harness.config import Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig
from harness.vision.faults import FaultInjector, FaultsConfig

RW = RunwayConfig(background_level=30, runway_level=200, marker_level=120)
CAM = Camera(CameraConfig(width_px=160, height_px=120), RW)
SEED = 11


def clean_frames(n):
    # approach on the 1:9 slope: consecutive frames differ (a duplicate is visible)
    return [CAM.render(Pose(-200.0 + 3 * k, 0.0, (200.0 - 3 * k) / 9, 0.0, 0.0, 0.0)) for k in range(n)]


def reference(cfg: FaultsConfig, seed: int, images):
    """Delivered frames, stamps and counts, written from the documented semantics."""
    rng = np.random.default_rng([seed, 0xFA17])
    counts = dict.fromkeys(("dropout", "duplicate", "salt", "noise", "blur", "occlusion"), 0)
    burst, previous, previous_k = 0, None, -1
    out = []
    for k, image in enumerate(images):
        u_drop, u_dup = rng.random(2)
        if burst == 0 and cfg.dropout_prob > 0 and u_drop < cfg.dropout_prob:
            burst = cfg.dropout_burst_frames
        if burst > 0:
            burst -= 1
            counts["dropout"] += 1
            img = np.full(image.shape, RW.background_level, dtype=np.uint8)
        elif cfg.duplicate_prob > 0 and previous is not None and u_dup < cfg.duplicate_prob:
            counts["duplicate"] += 1
            if cfg.noise_sigma > 0:
                rng.normal(0.0, cfg.noise_sigma, image.shape)
            if cfg.salt_prob > 0:
                rng.random(image.shape)
            out.append((previous.copy(), previous_k))
            continue
        else:
            img = image.copy()
        if cfg.occlusion_fraction > 0:
            img[:, : int(round(cfg.occlusion_fraction * img.shape[1]))] = RW.background_level
            counts["occlusion"] += 1
        if cfg.blur_px > 0:
            img = cv2.GaussianBlur(img, (0, 0), cfg.blur_px)
            counts["blur"] += 1
        if cfg.noise_sigma > 0:
            noise = rng.normal(0.0, cfg.noise_sigma, img.shape).astype(np.float32)
            img = np.clip(np.rint(img.astype(np.float32) + noise), 0, 255).astype(np.uint8)
            counts["noise"] += 1
        if cfg.salt_prob > 0:
            img[rng.random(img.shape) < cfg.salt_prob] = RW.runway_level
            counts["salt"] += 1
        previous, previous_k = img, k
        out.append((img, k))
    return out, counts


CONFIGS = {
    "all": FaultsConfig(dropout_prob=0.1, dropout_burst_frames=3, duplicate_prob=0.25, salt_prob=0.02,
                        noise_sigma=6.0, blur_px=0.8, occlusion_fraction=0.3),
    "noise+salt+dup": FaultsConfig(duplicate_prob=0.3, salt_prob=0.05, noise_sigma=12.0),
    "salt+dup": FaultsConfig(duplicate_prob=0.3, salt_prob=0.05),
    "dropout": FaultsConfig(dropout_prob=0.2, dropout_burst_frames=2),
    "occlusion": FaultsConfig(occlusion_fraction=0.45),
    "blur": FaultsConfig(blur_px=1.3),
}


@pytest.mark.parametrize("name", list(CONFIGS))
def test_delivered_frames_match_the_documented_draws(name):
    cfg = CONFIGS[name]
    images = clean_frames(60)
    originals = [img.copy() for img in images]
    inj = FaultInjector(cfg, SEED, RW)
    got = [inj.deliver(k, img) for k, img in enumerate(images)]
    want, counts = reference(cfg, SEED, images)
    for k, ((g_img, g_k), (w_img, w_k)) in enumerate(zip(got, want)):
        assert g_k == w_k, k
        assert g_img.dtype == np.uint8 and np.array_equal(g_img, w_img), k
    assert inj.counts() == counts
    # every configured fault happened (else the comparison above proves little)
    for key, field in (("dropout", "dropout_prob"), ("duplicate", "duplicate_prob"), ("salt", "salt_prob"),
                       ("noise", "noise_sigma"), ("blur", "blur_px"), ("occlusion", "occlusion_fraction")):
        assert (counts[key] > 0) == bool(getattr(cfg, field)), key
    # the camera's frames are never modified in place
    assert all(np.array_equal(a, b) for a, b in zip(images, originals))


def test_a_duplicate_is_the_previous_delivered_frame_with_its_stamp():
    cfg = FaultsConfig(duplicate_prob=0.5, noise_sigma=4.0)
    images = clean_frames(40)
    inj = FaultInjector(cfg, SEED, RW)
    delivered = []
    for k, img in enumerate(images):
        out, stamp = inj.deliver(k, img)
        if stamp != k:
            # stale: the last fresh frame again, with that frame's stamp
            fresh = [d for d in delivered if d[1] == d[2]][-1]
            assert stamp == fresh[1] and np.array_equal(out, fresh[0])
            assert out is not fresh[0]          # a copy: the caller may keep or change it
        delivered.append((out, stamp, k))
    stale = sum(1 for _, s, k in delivered if s != k)
    assert stale == inj.counts()["duplicate"] > 0
    assert delivered[0][1] == 0                 # nothing to duplicate before the first frame


def test_dropout_burst_starts_only_when_the_last_one_ended():
    # with probability 1 a burst starts at every frame where none runs: all frames blank
    inj = FaultInjector(FaultsConfig(dropout_prob=1.0, dropout_burst_frames=4), SEED, RW)
    imgs = [inj.corrupt(k, img) for k, img in enumerate(clean_frames(10))]
    assert all((img == RW.background_level).all() for img in imgs)
    assert inj.counts()["dropout"] == 10


def test_occlusion_covers_the_rounded_share_of_columns_from_the_left():
    img = np.full((4, 10), RW.runway_level, dtype=np.uint8)
    for frac, cols in ((0.25, 2), (0.35, 4), (0.5, 5), (1.0, 10)):   # round(2.5) = 2, round(3.5) = 4
        out = FaultInjector(FaultsConfig(occlusion_fraction=frac), SEED, RW).corrupt(0, img)
        assert (out[:, :cols] == RW.background_level).all() and (out[:, cols:] == RW.runway_level).all()
    assert (img == RW.runway_level).all()


def test_default_runway_levels():
    # without a runway the injector paints the default RunwayConfig's levels
    img = np.full((8, 8), 77, dtype=np.uint8)
    out = FaultInjector(FaultsConfig(dropout_prob=1.0), SEED).corrupt(0, img)
    assert (out == RunwayConfig().background_level).all()
    out = FaultInjector(FaultsConfig(salt_prob=1.0), SEED).corrupt(0, img)
    assert (out == RunwayConfig().runway_level).all()


@pytest.mark.parametrize("field,value", [("dropout_prob", 0.1), ("salt_prob", 0.1), ("noise_sigma", 1.0),
                                         ("blur_px", 1.0), ("occlusion_fraction", 0.1),
                                         ("duplicate_prob", 0.1)])
def test_any_active_for_each_fault(field, value):
    assert FaultsConfig(**{field: value}).any_active
    assert not FaultsConfig().any_active
    # the detector mode and the burst length corrupt nothing by themselves
    assert not FaultsConfig(robust_detector=True, dropout_burst_frames=5).any_active


def test_initial_counts_are_zero_for_every_fault():
    inj = FaultInjector(FaultsConfig(), SEED, RW)
    assert inj.counts() == {"dropout": 0, "duplicate": 0, "salt": 0, "noise": 0, "blur": 0, "occlusion": 0}
    c = inj.counts()
    c["salt"] = 5                               # a copy: the caller cannot change the injector's
    assert inj.counts()["salt"] == 0
