"""The depth image's per-pixel arithmetic, compiled (Numba): read-back to metres, incidence, noise.

A 640 x 480 capture is 307,200 pixels, and each of these steps written as NumPy array
expressions made 10-40 passes over the image: about 6 ms of a rendered noisy capture's 11.5 ms on
this project's 2-core machines, against 2.5 ms for drawing the view and reading it back. Each
kernel here does one pass (three for the incidence's slopes), in the same IEEE operations, in the
same order and at the same precision as the array expressions it replaces
(:mod:`placebench.compiled`), so every pixel comes out the same bit for bit;
``tests/test_depth_kernels.py`` holds the array expressions as the specification and compares
them on synthetic images and a rendered view.

The noise kernel draws its standard normals itself, from the capture's generator: Numba's
``Generator`` methods are NumPy's algorithms (the same ziggurat and tables) on the same bit
generator, through its C interface, so it draws the numbers ``standard_normal`` would and leaves
the generator where NumPy would (tested for NumPy's four bit generators), with no call back to
Python and no array handed between them. The draws fill the output in a loop of their own and
the arithmetic follows in a loop that vectorizes: 1.1 ms for both, where NumPy's draws alone
took 3 ms. The uniform draws stay in NumPy, whose bulk fill is faster than Numba's draw by draw.
What the kernels do not do: the grazing angle's ``arccos`` (NumPy's vectorized ``arccos`` may
differ from the C library's in the last bits; it runs on the few grazing pixels alone).
"""

from __future__ import annotations

import numpy as np
from numba import types
from numpy.typing import NDArray

from placebench.compiled import inlined, kernel

_HALF = np.float32(0.5)
_TWO = np.float32(2.0)
_SMOOTH_SLACK = np.float32(1e-4)
_ONE32 = np.float32(1.0)
_ZERO32 = np.float32(0.0)


#: A camera's rays, shared read-only by its frames, shape (H * W, 3).
_READ_ONLY_RAYS = types.Array(types.float64, 2, "C", readonly=True)

#: ``numpy.random.Generator``, whatever its bit generator (Numba draws through its C interface).
_GENERATOR = types.NumPyRandomGeneratorType("NumPyRandomGeneratorType")


@kernel("float64[:, ::1](float32[:, ::1], float64, float64, float64)")
def read_back_metres(
    raw: NDArray[np.float32], c: float, d: float, far: float
) -> NDArray[np.float64]:  # pragma: no cover - compiled
    """OpenGL's depth buffer to depth along the optical axis, metres (0 beyond ``far``).

    Args:
        raw: The depth buffer as read back (bottom row first), shape (H, W), in [0, 1].
        c: ``near / (far - near)`` of the projection, as float32 arithmetic gives it.
        d: ``far * near / (far - near)``, likewise.
        far: Depths beyond this are no return, metres.

    Returns:
        Shape (H, W), top row first, each value rounded to float32 (the depth buffer's own
        precision) and held as float64.
    """
    h, w = raw.shape
    out = np.empty((h, w), dtype=np.float64)
    for i in range(h):
        row = h - 1 - i
        for j in range(w):
            x = np.float64(np.float32(d / (np.float64(raw[row, j]) + c)))
            out[i, j] = x if x <= far else 0.0
    return out


@inlined
def _same_surface(
    fwd: np.float32, bwd: np.float32, z: np.float32
) -> np.float32:  # pragma: no cover - compiled
    """A pixel's slope from its forward and backward differences (``depth_render``'s rule).

    The central difference where both slopes are alike (``max <= 2 min + 1e-4 z``, false where
    either is NaN), else the smaller, else (NaN forward) the backward one. ``max(af, ab) <= 2
    min(af, ab) + t`` is written as both ``af <= 2 ab + t`` and ``ab <= 2 af + t``: the one for
    the larger is the same float32 expression, and the other holds whenever both are numbers.
    """
    af = abs(fwd)
    ab = abs(bwd)
    one_sided = bwd if (np.isnan(fwd) | (ab < af)) else fwd
    t = _SMOOTH_SLACK * z
    smooth = (af <= _TWO * ab + t) & (ab <= _TWO * af + t)
    return _HALF * (fwd + bwd) if smooth else one_sided


@kernel("float64[:, ::1](float64[:, ::1], float64[::1], float64[::1])")
def cos_incidence(
    depth: NDArray[np.float64], ray_x: NDArray[np.float64], ray_y: NDArray[np.float64]
) -> NDArray[np.float64]:  # pragma: no cover - compiled
    """|cos| of each ray's angle to the surface normal from the depth image (float32 arithmetic).

    The compiled form of :func:`placebench.robot.depth_render.cos_incidence_from_depth`, which
    documents the geometry. A first or last row or column has one neighbour, whose difference
    it takes (NaN if either has no return).
    """
    h, w = depth.shape
    z = np.empty((h, w), dtype=np.float32)
    for i in range(h):
        for j in range(w):
            v = depth[i, j]
            z[i, j] = np.float32(v) if v > 0 else np.float32(np.nan)
    zu = np.empty((h, w), dtype=np.float32)
    zv = np.empty((h, w), dtype=np.float32)
    for i in range(h):
        zu[i, 0] = z[i, 1] - z[i, 0]
        for j in range(1, w - 1):
            zu[i, j] = _same_surface(z[i, j + 1] - z[i, j], z[i, j] - z[i, j - 1], z[i, j])
        zu[i, w - 1] = z[i, w - 1] - z[i, w - 2]
    for j in range(w):
        zv[0, j] = z[1, j] - z[0, j]
        zv[h - 1, j] = z[h - 1, j] - z[h - 2, j]
    for i in range(1, h - 1):
        for j in range(w):
            zv[i, j] = _same_surface(z[i + 1, j] - z[i, j], z[i, j] - z[i - 1, j], z[i, j])
    f = np.float32(1.0 / (ray_x[1] - ray_x[0]))
    a = ray_x.astype(np.float32)
    out = np.empty((h, w), dtype=np.float64)
    for i in range(h):
        b = np.float32(ray_y[i])
        for j in range(w):
            zf = z[i, j] / f
            u = zu[i, j]
            v = zv[i, j]
            nz = a[j] * u + b * v + zf
            c = zf / np.sqrt((u * u + v * v + nz * nz) * (a[j] * a[j] + b * b + _ONE32))
            out[i, j] = np.float64(min(max(c, _ZERO32), _ONE32)) if np.isfinite(c) else 1.0
    return out


@kernel(
    types.float64[:, ::1](
        types.float64[:, ::1],
        _GENERATOR,
        types.float64,
        types.float64,
        types.float64,
        types.float64,
        types.float64,
    )
)
def noisy_depth(
    depth: NDArray[np.float64],
    rng: np.random.Generator,
    axial_a: float,
    axial_b: float,
    axial_c: float,
    fb: float,
    subpixel: float,
) -> NDArray[np.float64]:  # pragma: no cover - compiled
    """Axial noise and disparity quantization of every pixel (float64 arithmetic).

    Args:
        depth: True depth, shape (H, W), metres; 0 where no return (drawn at 1 m, then dropped).
        rng: The capture's generator: each pixel draws one standard normal from it, in C order
            (the numbers ``rng.standard_normal(size=depth.shape)`` gives: Numba's Generator
            methods are NumPy's algorithms on the same bit generator, and advance its state).
        axial_a: Constant term of the axial standard deviation, metres.
        axial_b: Its quadratic term, metres per square metre.
        axial_c: Depth of its minimum, metres.
        fb: Focal length times baseline, pixel metres.
        subpixel: Disparity resolution, pixels.

    Returns:
        The noisy, quantized depth, shape (H, W), metres (missing returns not yet dropped).
    """
    h, w = depth.shape
    out = np.empty((h, w), dtype=np.float64)
    for i in range(h):  # the draws first, in their own loop: the arithmetic's loop vectorizes
        for j in range(w):
            out[i, j] = rng.standard_normal()
    for i in range(h):
        for j in range(w):
            v = depth[i, j]
            z = v if v > 0 else 1.0
            sigma = z - axial_c
            sigma = sigma * sigma
            sigma = sigma * axial_b
            sigma = sigma + axial_a
            noisy = out[i, j] * sigma + z
            disparity = max(noisy, 1e-3)
            disparity = fb / disparity
            disparity = disparity / subpixel
            disparity = np.rint(disparity)
            disparity = disparity * subpixel
            disparity = max(disparity, subpixel)
            out[i, j] = fb / disparity
    return out


@kernel("void(float64[:, ::1], float64[:, ::1], boolean[:, ::1], float64, float64, float64)")
def drop_missing(
    noisy: NDArray[np.float64],
    depth: NDArray[np.float64],
    valid: NDArray[np.bool_],
    edge_jump: float,
    lo: float,
    hi: float,
) -> None:  # pragma: no cover - compiled
    """Zeroes, in place, the returns the projector's shadow hides and those outside the range.

    A pixel loses its return where its true depth is farther, by more than ``edge_jump`` of
    the nearer, than a 4-neighbour's (the far side of a depth edge), or where ``valid`` is
    False already (no return, or dropped at a grazing angle); then any depth outside
    [``lo``, ``hi``] is zeroed. Each pair of neighbours is tested once, row pairs then column
    pairs, into a mask, and the mask applied in a last flat pass: loops without branches, which
    vectorize.

    Args:
        noisy: The noisy depth, shape (H, W), metres; overwritten.
        depth: The true depth, shape (H, W), metres.
        valid: Which pixels still have a return, shape (H, W) (not changed).
        edge_jump: Relative depth jump that counts as an edge.
        lo: Nearest measurable depth, metres.
        hi: Farthest measurable depth, metres.
    """
    h, w = depth.shape
    far = np.zeros((h, w), dtype=np.bool_)
    for i in range(h - 1):
        a, b = depth[i + 1], depth[i]
        far_a, far_b = far[i + 1], far[i]
        for j in range(w):
            jump = abs(a[j] - b[j]) > min(a[j], b[j]) * edge_jump
            far_a[j] |= jump & (a[j] > b[j])
            far_b[j] |= jump & (b[j] > a[j])
    for i in range(h):
        row, far_row = depth[i], far[i]
        for j in range(w - 1):
            jump = abs(row[j + 1] - row[j]) > min(row[j + 1], row[j]) * edge_jump
            far_row[j + 1] |= jump & (row[j + 1] > row[j])
            far_row[j] |= jump & (row[j] > row[j + 1])
    flat, kept, hidden = noisy.reshape(-1), valid.reshape(-1), far.reshape(-1)
    for k in range(flat.size):
        x = flat[k]
        flat[k] = x if (kept[k] & (lo <= x) & (x <= hi) & ~hidden[k]) else 0.0


@kernel(types.float64[:, ::1](types.float64[::1], _READ_ONLY_RAYS, types.int64[::1]))
def ray_points(
    depth: NDArray[np.float64], rays: NDArray[np.float64], pixels: NDArray[np.int64]
) -> NDArray[np.float64]:  # pragma: no cover - compiled
    """Each listed pixel's point in the camera's frame: its ray times its depth.

    Args:
        depth: The frame's depth, flat, shape (H * W,), metres.
        rays: Each pixel's ray scaled to z = 1, shape (H * W, 3).
        pixels: The flat pixel indices, shape (N,).

    Returns:
        Shape (N, 3), metres (``rays[pixels] * depth[pixels, None]``).
    """
    out = np.empty((pixels.size, 3), dtype=np.float64)
    for n in range(pixels.size):
        p = pixels[n]
        d = depth[p]
        out[n, 0] = rays[p, 0] * d
        out[n, 1] = rays[p, 1] * d
        out[n, 2] = rays[p, 2] * d
    return out
