"""A Kinect-1 depth noise model: axial noise, disparity quantization, missing returns.

- Axial noise grows with the square of depth: sigma(z) = a + b (z - c)^2, with the constants of
  Nguyen, Izadi and Lovell (3DIMPVT 2012) for the Kinect 1: a = 1.2 mm, b = 1.9 mm/m^2, c = 0.4 m.
- Disparity quantization: the Kinect measures disparity d = f B / z in 1/8-pixel steps
  (f = 580 px, baseline B = 7.5 cm), so depth comes in steps of z^2 / (8 f B).
- Missing returns at grazing angles (the probability of a return falls from 1 at 70 deg between
  ray and surface normal to 0 at 85 deg) and on the far side of depth edges (the projector's
  shadow).

Every random draw comes from the trial's generator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from placebench.robot import depth_kernels


@dataclass(frozen=True)
class KinectNoise:
    """Parameters of the noise model (SI units).

    Attributes:
        enabled: Whether any noise is applied.
        axial_a: Constant term of the axial standard deviation, metres.
        axial_b: Quadratic term, metres per square metre.
        axial_c: Depth of the minimum, metres.
        focal_px: Focal length of the IR camera, pixels.
        baseline: Projector-camera baseline, metres.
        subpixel: Disparity resolution, pixels (Kinect: 1/8).
        grazing_start: Angle from the surface normal where returns start to go missing, radians.
        grazing_end: Angle beyond which no return comes back, radians.
        edge_jump: Relative depth jump between neighbours that counts as an edge.
    """

    enabled: bool = True
    axial_a: float = 0.0012
    axial_b: float = 0.0019
    axial_c: float = 0.4
    focal_px: float = 580.0
    baseline: float = 0.075
    subpixel: float = 0.125
    grazing_start: float = math.radians(70.0)
    grazing_end: float = math.radians(85.0)
    edge_jump: float = 0.04

    def axial_sigma(self, z: NDArray[np.float64] | float) -> NDArray[np.float64]:
        """Standard deviation of the axial noise at depth ``z``, metres."""
        zz = np.asarray(z, dtype=float)
        return self.axial_a + self.axial_b * (zz - self.axial_c) ** 2

    def quantization_step(self, z: NDArray[np.float64] | float) -> NDArray[np.float64]:
        """Depth step of one disparity quantum at depth ``z``, metres."""
        zz = np.asarray(z, dtype=float)
        return zz**2 * self.subpixel / (self.focal_px * self.baseline)

    def std(self, z: NDArray[np.float64] | float) -> NDArray[np.float64]:
        """Total standard deviation of a depth reading at ``z`` (axial noise and quantization)."""
        return np.sqrt(self.axial_sigma(z) ** 2 + self.quantization_step(z) ** 2 / 12.0)

    def apply(
        self,
        depth: NDArray[np.float64],
        cos_incidence: NDArray[np.float64],
        rng: np.random.Generator,
        window: tuple[float, float] = (0.0, math.inf),
    ) -> NDArray[np.float64]:
        """Noisy depth image from a true one.

        Args:
            depth: True depth along the optical axis, shape (H, W), metres; 0 where no return.
            cos_incidence: |cos| of the angle between each ray and the surface normal, (H, W).
            rng: The trial's random generator.
            window: The camera's (min, max) measurable depth, metres: a reading outside it is no
                return.

        Returns:
            The noisy depth, shape (H, W), 0 where the return is missing.

        Raises:
            TypeError: If ``rng`` is not a ``numpy.random.Generator`` (a legacy ``RandomState``
                draws other numbers, and the compiled noise takes a Generator only).
        """
        lo, hi = window
        if not self.enabled:
            return np.where((depth >= lo) & (depth <= hi), depth, 0.0)
        # The formulas of the docstrings, per pixel, compiled (depth_kernels: the same numbers bit
        # for bit as the array expressions, tests/test_depth_camera.py). Every pixel draws one
        # standard normal (inside the kernel), then one uniform, from the trial's generator, as
        # it always has.
        if not isinstance(rng, np.random.Generator):  # the kernel draws from a Generator only
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        depth = np.ascontiguousarray(depth, dtype=np.float64)
        noisy = depth_kernels.noisy_depth(
            depth,
            rng,
            self.axial_a,
            self.axial_b,
            self.axial_c,
            self.focal_px * self.baseline,
            self.subpixel,
        )
        # Grazing angles: a return is kept with probability keep_p (1 where the angle is below
        # the start, so only grazing pixels' uniform draws can drop them).
        span = max(self.grazing_end - self.grazing_start, 1e-9)
        uniform = rng.random(size=depth.shape)
        valid = depth > 0
        flat = valid.reshape(-1)  # a view: writing either writes both
        cos_incidence = np.ascontiguousarray(cos_incidence, dtype=np.float64)
        grazing = np.flatnonzero(cos_incidence < math.cos(self.grazing_start))
        angle = np.arccos(np.clip(cos_incidence.reshape(-1)[grazing], 0.0, 1.0))
        keep_p = np.clip((self.grazing_end - angle) / span, 0.0, 1.0)
        flat[grazing] &= uniform.reshape(-1)[grazing] < keep_p
        # The far side of depth edges (4-neighbourhood), then the window.
        depth_kernels.drop_missing(noisy, depth, valid, self.edge_jump, float(lo), float(hi))
        return noisy
