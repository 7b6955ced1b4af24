"""The camera-to-intervals pipeline outside the loop: render, detect, measure, truth.

One object for every place that checks or times the vision stack on poses
(the randomized soundness test, ``scripts/bench_vision.py``,
``scripts/fault_containment.py``): the same camera, detector and measurement
model the loop's built-ins use.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.config import GlideSlopeConfig, Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig
from harness.vision.detector import Detector, ImageTolerance, NotSeen
from harness.vision.horizon import HorizonBound, HorizonInterval
from harness.vision.measurement import Measurement, MeasurementConfig, MeasurementModel, Truth, violations


@dataclass(frozen=True)
class Seen:
    """What the pipeline made of one pose."""

    image: np.ndarray
    detection: object
    #: None when the detector said NotSeen or the measurement could not be bounded
    measurement: Measurement | None
    truth: Truth
    #: the horizon's bank and pitch (None: the camera paints no sky, or none in view); with a
    #: horizon, ``image`` is the camera's with the sky painted as ground, as the detector reads it
    horizon: HorizonInterval | None = None

    @property
    def violations(self) -> list[str]:
        """The quantities whose truth lies outside their interval (empty when not measured)."""
        return violations(self.measurement, self.truth) if self.measurement is not None else []


class VisionPipeline:
    """Camera, detector and measurement model of one camera and runway.

    Parameters
    ----------
    camera, runway, glide_slope : the scenario's sections.
    tolerance : ImageTolerance, optional
        the detector's robust mode (None: strict).
    measurement : MeasurementConfig, optional
        the measurement model's settings (None: the defaults).
    """

    def __init__(self, camera: CameraConfig, runway: RunwayConfig, glide_slope: GlideSlopeConfig | None = None,
                 tolerance: ImageTolerance | None = None, measurement: MeasurementConfig | None = None):
        self.camera = Camera(camera, runway)
        self.detector = Detector(camera, runway, tolerance)
        self.measurement = MeasurementModel(camera, runway, glide_slope or GlideSlopeConfig(), measurement)
        #: the horizon's reader when the camera paints the sky (``camera.horizon``), as in the loop
        self.horizon = HorizonBound(camera, runway) if getattr(camera, "horizon", False) else None

    def render(self, pose: Pose) -> np.ndarray:
        return self.camera.render(pose)

    def see(self, pose: Pose, image: np.ndarray | None = None, two_row: bool = False) -> Seen:
        """The pipeline on ``pose`` (or on ``image``, a rendering of it, e.g. with faults)."""
        image = self.camera.render(pose) if image is None else image
        hz = None
        if self.horizon is not None:
            hz = self.horizon.bound(image)
            image = self.horizon.ground(image)
        d = self.detector.detect(image)
        if self.horizon is not None:
            d = self.horizon.check(d, hz)
        m = None if isinstance(d, NotSeen) else self.measurement.measure(d, two_row=two_row)
        return Seen(image, d, m, self.measurement.truth(pose, wbp_row=getattr(d, "wbp_row", None)), hz)
