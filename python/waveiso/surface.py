"""Single algebraic surfaces (paper §4.1, Figure 4): ``AlgebraicSurface``.

    import waveiso
    s = waveiso.AlgebraicSurface("x^2 + y^2 + z^2 - (x*y*z)^3 - x^2*y - 1", box=((-1.5,) * 3, (1.5,) * 3))
    frame = s.render(waveiso.Camera.framing(s, width=640, height=480))     # our method
    ff = s.render(camera, method="frustum")                                 # the baseline [RS08]
    frame.depth, frame.normal, frame.image, frame.stats

The surface is {f = 0} inside the box, f a polynomial in x, y, z (world coordinates) of degree at
most MAX_AXIS_DEGREE in each, given as a formula (waveiso.polynomial: parsed, never evaluated)
or as its coefficient array c[i][j][k] of x^i y^j z^k. Renders follow the volume renderer's
conventions (DESIGN §1): the same Camera, depth (world distance from the eye to the first point
of the surface in the box along each pixel's unit ray, +inf on a miss), normals (unit gradient
of f, towards increasing f) and shading, in the same Frame.

Methods: "exact" composes f along each ray's segment in the box and finds the first root (the
paper's method, compose_surface.h); "frustum" is the frustum form of Reimers & Seland [RS08] that
the paper compares against in Figure 4. Both use the same root finder, by default iterating to a
tolerance of 1e-6 of the ray's segment in the box; ``tolerance=0`` runs the paper's Figure 4
setting instead, 6(d+1) fixed iterations for polynomials of degree d (or ``iterations``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from waveiso import _core
from waveiso.polynomial import MAX_AXIS_DEGREE, coefficient_array, format_polynomial, parse_polynomial
from waveiso.render import BackendUnavailableError, Camera, Frame, _check_frame_memory, _require_backend

__all__ = ["DEFAULT_BOX", "MAX_AXIS_DEGREE", "SURFACE_COMPOSITIONS", "SURFACE_METHODS", "AlgebraicSurface"]

DEFAULT_BOX = ((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0))
SURFACE_METHODS: tuple[str, ...] = _core.SURFACE_METHODS
SURFACE_COMPOSITIONS: tuple[str, ...] = _core.SURFACE_COMPOSITIONS


def _box(value: Any) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    try:
        box = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"box: expected ((x0, y0, z0), (x1, y1, z1)), got {value!r}") from None
    if box.shape != (2, 3):
        raise ValueError(f"box: expected ((x0, y0, z0), (x1, y1, z1)), got {value!r}")
    if not np.all(np.isfinite(box)):
        raise ValueError(f"box: expected finite corners, got {value!r}")
    if not np.all(box[0] < box[1]):
        raise ValueError(f"box: expected x0 < x1, y0 < y1 and z0 < z1, got {value!r}")
    lo, hi = (tuple(float(v) for v in corner) for corner in box)
    return lo, hi  # type: ignore[return-value]


def _optional_int(name: str, value: Any) -> int | None:
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer, got {value!r}")
    return int(value)


def _optional_real(name: str, value: Any) -> float | None:
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name}: expected a number, got {value!r}")
    return float(value)


def _name(name: str, value: Any, example: str) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected a name such as '{example}', got {value!r}")
    return value


def _unpickle_surface(cls: type, text: str, coefficients: np.ndarray, box: tuple, threads: int) -> AlgebraicSurface:
    surface = cls(coefficients, box, threads=threads)
    surface._text = text
    return surface


class AlgebraicSurface:
    """The surface {f = 0} of a trivariate polynomial f inside an axis-aligned box.

    AlgebraicSurface(polynomial, box=((-1, -1, -1), (1, 1, 1)), *, threads=0)

    Args:
        polynomial: a formula in x, y, z such as "x^2 + y^2 + z^2 - 1" (waveiso.polynomial), or
            the coefficient array c[i][j][k] of x^i y^j z^k (anything numpy reads as a 3-D array,
            1..MAX_AXIS_DEGREE+1 entries per axis).
        box: ((x0, y0, z0), (x1, y1, z1)), the world box the surface is rendered in.
        threads: threads of the renderer, 0 for every core.

    PolynomialSyntaxError (a ValueError) for a bad formula, ValueError for a degree above
    MAX_AXIS_DEGREE, a non-finite coefficient, an empty box or a constant polynomial (which has
    no surface), TypeError for arguments of the wrong kind. Surfaces can be pickled.
    """

    def __init__(self, polynomial: str | Any, box: Any = DEFAULT_BOX, *, threads: int = 0) -> None:
        if isinstance(polynomial, str):
            coefficients = parse_polynomial(polynomial)
            self._text = polynomial.strip()
        else:
            coefficients = coefficient_array(polynomial)
            self._text = format_polynomial(coefficients)
        self._box = _box(box)
        self._coefficients = coefficients
        self._coefficients.flags.writeable = False
        self._threads = _optional_int("threads", threads) or 0
        self._impl = _core.Surface(np.ascontiguousarray(coefficients), self._box[0], self._box[1], self._threads)

    def __reduce__(self) -> tuple:
        # Picklable (to worker processes, say), unlike its native renderer: rebuilt from the
        # coefficients, which reproduce it exactly, keeping the formula as it was written.
        return _unpickle_surface, (type(self), self._text, self._coefficients, self._box, self._threads)

    @classmethod
    def example(cls, name: str, *, threads: int = 0) -> AlgebraicSurface:
        """A built-in surface by name (waveiso.surface_examples.EXAMPLES: the paper's Figure 4)."""
        from waveiso.surface_examples import example

        e = example(name)
        return cls(e.polynomial, e.box, threads=threads)

    @property
    def expression(self) -> str:
        """The formula (as given, or written out from the coefficients)."""
        return self._text

    @property
    def coefficients(self) -> np.ndarray:
        """float64 c[i][j][k] of x^i y^j z^k (read-only)."""
        return self._coefficients

    @property
    def box(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        return self._box

    @property
    def bounds(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """The box, as Volume.bounds names a volume's: what Camera.framing frames."""
        return self._box

    @property
    def degree(self) -> int:
        """Total degree d of f, the degree of f along any ray."""
        return self._impl.degree

    @property
    def axis_degrees(self) -> tuple[int, int, int]:
        return self._impl.axis_degrees

    def evaluate(self, points: Any) -> np.ndarray:
        """f at world points of shape (..., 3), in float64 from the coefficients (for checks)."""
        p = np.asarray(points, dtype=np.float64)
        if p.shape[-1:] != (3,):
            raise ValueError(f"points: expected an array of shape (..., 3), got {p.shape}")
        value = np.zeros(p.shape[:-1])
        for i, j, k in np.argwhere(self._coefficients != 0):
            value += self._coefficients[i, j, k] * p[..., 0] ** i * p[..., 1] ** j * p[..., 2] ** k
        return value

    def render(self, camera: Camera, rootfinder: str = "lr81", composition: str = "auto", method: str = "exact",
               backend: str = "cpu", *, iterations: int | None = None, tolerance: float | None = None,
               threads: int | None = None) -> Frame:
        """Render the surface as seen by `camera`.

        Args:
            camera: a waveiso.Camera.
            rootfinder: "lr81" (default), "mr07", "rf" or "sturm" (paper Table 2).
            composition: our method's composition (compose_surface.h): "homogeneous" (degree d,
                the true degree along the ray), "tensor" (the paper's eq. (3) with the box as one
                cell: degree 3D, D the largest per-axis degree), or "auto" (default: "tensor"
                where 3D = d and D = 1, as for tri-linear f such as the Figure 4 surface (a),
                "homogeneous" elsewhere: the cheaper of the two where they coincide). Ignored by method "frustum".
            method: "exact" (our method) or "frustum" (the frustum form [RS08]).
            backend: "cpu" or "cuda" (waveiso.backends() lists what this machine runs; elsewhere
                "cuda" raises BackendUnavailableError saying why, as for a root finder without
                CUDA surface kernels in this build).
            tolerance: > 0 iterates until the finder's error estimate, in units of the ray's
                segment in the box, is below it; None: 1e-6. 0: fixed iterations.
            iterations: the fixed count when tolerance is 0; None: the paper's Figure 4
                setting, 6(n+1) for ray polynomials of degree n (at most MAX_ITERATIONS).
            threads: override the surface's thread count for this frame.

        Returns:
            A Frame (iso 0); frame.stats holds render_ms (the whole frame), setup_ms (the frustum
            form's per-frame part), rays, box_rays (rays that meet the box), hits, mrays_per_s,
            threads, width, height, degree (of the ray polynomials), surface_degree, axis_degrees,
            method, composition (used; None for "frustum"), rootfinder, iterations, tolerance,
            root_iterations (over all rays), backend; with backend="cuda" also device, kernel_ms and
            download_ms (setup_ms then includes uploading the frustum form's tables, and the
            surface's coefficients when they changed; threads is 0).
        """
        backend = _require_backend(backend)
        if backend == "cuda" and isinstance(rootfinder, str):
            compiled = _core.cuda_status()["surface_rootfinders"]
            if rootfinder.lower() in _core.ROOT_FINDERS and rootfinder.lower() not in compiled:
                raise BackendUnavailableError(
                    f"rootfinder: this build's CUDA backend has surface kernels for {', '.join(compiled)} only, got "
                    f"{rootfinder!r} (pip builds compile LR81 alone; pass -C cmake.define.WAVEISO_CUDA_KERNELS=all)")
        if not isinstance(camera, Camera):
            raise TypeError(f"camera: expected a waveiso.Camera, got {type(camera).__name__}")
        tolerance = _optional_real("tolerance", tolerance)
        if tolerance is not None and not (math.isfinite(tolerance) and tolerance >= 0):
            raise ValueError(f"tolerance: expected a finite number >= 0, got {tolerance}")
        depth, normal, image, level, stats = self._impl.render(  # memory: after the core's argument checks
            camera.eye, camera.target, camera.up, camera.fov_y, camera.width, camera.height,
            _name("rootfinder", rootfinder, "lr81"), _name("composition", composition, "auto"),
            _name("method", method, "exact"), _optional_int("iterations", iterations), tolerance,
            _optional_int("threads", threads), backend, lambda: _check_frame_memory(camera))
        stats["expression"] = self._text
        stats["box"] = [list(self._box[0]), list(self._box[1])]
        return Frame(depth, normal, image, level, stats, camera, 0.0)

    def __repr__(self) -> str:
        return f"<waveiso.AlgebraicSurface {self._text!r} degree {self.degree} in box {self._box}>"
