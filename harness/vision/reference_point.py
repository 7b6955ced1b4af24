"""Moving the output signals from the camera to the CG, soundly.

The camera sits ``l`` metres ahead of the CG on the body's longitudinal axis.
Its own ``theta_p`` therefore moves with the pitch: ``l sin(theta) / d`` is a
few tenths of a degree near the runway, comparable to the glide-slope errors
the controller must remove, and it is an input-to-output path the
reduced-order model of §IV-B does not have (the model's aircraft is a point).
Flying the camera's ``theta_p`` made even the oracle estimator (true outputs)
drive the c172p into the ground; flying the CG's lands it. So the estimator
and the MPC work with the CG's signals:

* ``y1_cg = theta_p,cg - theta`` and
* ``z_cg = mu / d_cg`` (``mu = fx * runway width``, ``d_cg`` the CG's distance
  to the runway's beginning),

obtained from the camera's sound intervals on ``y1`` and ``z`` by exact
geometry. In the vertical plane through the runway's centre line, with
``psi = -(y1_cam + gamma_R)`` the depression of the runway's beginning below
the body axis and ``eps = l / rho`` (``rho`` the camera's in-plane distance)::

    y1_cg = y1_cam + atan(eps sin(psi) / (1 + eps cos(psi)))

which is increasing in ``y1_cam`` (for ``eps < 1``) and monotone in ``eps``
(with the sign of ``sin psi``), so its extremes over the box of ``y1_cam``
and ``eps`` lie at the box's corners. ``eps`` is bounded from the ``z``
interval: ``l z / mu <= eps <= l z / (mu cos(lambda_max))`` where
``lambda_max`` bounds the runway beginning's azimuth out of the vertical
plane (half the horizontal field of view plus ``max_yaw``: the beginning is
inside the image whenever it is detected). The yaw also shortens the
in-plane lever arm by ``cos(yaw)``; its effect on ``y1_cg`` is at most
``(1 - cos(max_yaw)) eps / (1 - eps)``, added as a margin.

For ``z``: ``d_cg^2 = d^2 + l^2 + 2 l d cos(psi3)`` with ``psi3`` the angle of
the beginning off the optical axis; inside the image ``cos(psi3)`` lies in
``[c_lo, 1]`` with ``c_lo`` the cosine of the half-diagonal field of view, and
``z_cg = z / sqrt(1 + eps^2 + 2 eps cos psi3)`` with ``eps = l z / mu`` is
increasing in ``z`` and decreasing in ``cos psi3``.

Stated assumption: ``|yaw| <= max_yaw`` (5 deg by default; the lateral hold
keeps it within a fraction of a degree).
"""

from __future__ import annotations

import math

from harness.config import PlantState, RunwayConfig
from harness.vision.camera import CameraConfig
from harness.vision.measurement import OutputIntervals, OutputTruth

#: bound on the heading relative to the runway assumed by the correction [rad]
MAX_YAW_RAD = math.radians(5.0)
_FP_MARGIN = 1e-12


class ReferencePoint:
    """Turns camera-referenced output intervals into CG-referenced ones.

    Parameters
    ----------
    camera, runway : the scenario's camera and runway
    gamma_r : float
        glide-slope angle gamma_R [rad] (negative)
    lever_m : float
        camera distance ahead of the CG along the body axis [m]; 0 leaves the
        signals unchanged.
    """

    def __init__(self, camera: CameraConfig, runway: RunwayConfig, gamma_r: float, lever_m: float,
                 max_yaw_rad: float = MAX_YAW_RAD):
        self.lever_m = float(lever_m)
        self.gamma_r = float(gamma_r)
        self.mu_px = camera.fx_px * runway.width_m
        self.max_yaw = float(max_yaw_rad)
        half_h = math.radians(camera.hfov_deg) / 2.0
        half_v = math.radians(camera.vfov_deg) / 2.0
        self.cos_lambda_max = math.cos(min(half_h + self.max_yaw, math.pi / 2 - 1e-6))
        self.c_lo = 1.0 / math.sqrt(1.0 + math.tan(half_h) ** 2 + math.tan(half_v) ** 2)

    # ----------------------------------------------------------------- intervals

    def _y1(self, y1_cam, eps):
        psi = -(y1_cam + self.gamma_r)
        return y1_cam + math.atan2(eps * math.sin(psi), 1.0 + eps * math.cos(psi))

    def _z(self, z_cam, c):
        eps = self.lever_m * z_cam / self.mu_px
        return z_cam / math.sqrt(1.0 + eps * eps + 2.0 * eps * c)

    def to_cg(self, iv: OutputIntervals) -> OutputIntervals | None:
        """CG-referenced intervals, or None when they cannot be bounded."""
        if self.lever_m == 0.0:
            return iv
        l, mu = self.lever_m, self.mu_px
        eps_lo = l * iv.z_lo / mu
        eps_hi = l * iv.z_hi / (mu * self.cos_lambda_max)
        values = (iv.y1_lo, iv.y1_hi, iv.z_lo, iv.z_hi)
        if not all(math.isfinite(v) for v in values) or iv.z_lo <= 0 or eps_hi >= 0.5:
            return None
        corners = [self._y1(y, e) for y in (iv.y1_lo, iv.y1_hi) for e in (eps_lo, eps_hi)]
        yaw_margin = (1.0 - math.cos(self.max_yaw)) * eps_hi / (1.0 - eps_hi)
        margin = yaw_margin + _FP_MARGIN * (1.0 + abs(iv.y1_lo) + abs(iv.y1_hi))
        z_lo = self._z(iv.z_lo, 1.0)
        z_hi = self._z(iv.z_hi, self.c_lo)
        return OutputIntervals(
            y1_lo=min(corners) - margin, y1_hi=max(corners) + margin,
            y2_lo=iv.y2_lo, y2_hi=iv.y2_hi,
            z_lo=z_lo * (1 - 1e-12), z_hi=z_hi * (1 + 1e-12),
        )

    # ----------------------------------------------------------------- truth

    def truth(self, state: PlantState) -> OutputTruth:
        """The CG's true outputs (what the CG-referenced intervals must contain)."""
        px, py, pz = state.px_m, state.py_m, state.pz_m
        if self.lever_m == 0.0:
            # camera at the reference point: the camera pose is the truth
            px, py, pz = state.camera.x_m, state.camera.y_m, state.camera.z_m
        y1 = (math.atan(pz / px) - self.gamma_r - state.theta_rad) if px < 0 else float("nan")
        d = math.sqrt(px * px + py * py + pz * pz)
        return OutputTruth(y1=y1, y2=state.theta_rad, z=self.mu_px / d if d > 0 else float("nan"))


def lever_arm_m(scenario) -> float:
    """The camera's distance ahead of the point whose signals the model describes:
    the CG for JSBSim; 0 for the linear plant, whose camera sits at its point."""
    if scenario.plant.kind == "linear":
        return 0.0
    return float(scenario.aircraft.camera_offset_x_m)


__all__ = ["ReferencePoint", "lever_arm_m", "MAX_YAW_RAD"]
