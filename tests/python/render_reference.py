"""Independent references for the renderer tests, in numpy float64: the camera of DESIGN §1,
fields whose isosurfaces are known exactly, their ray intersections, and a dense-sampling first
hit (scipy map_coordinates + bisection) for arbitrary volumes.

Nothing here calls waveiso: a mistake shared by the renderer and its reference cannot cancel.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import map_coordinates


def pixel_rays(eye, target, up, fov_y: float, width: int, height: int) -> np.ndarray:
    """Unit world directions (H, W, 3) of the pixel centre rays, DESIGN §1 word for word."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    up2 = np.cross(right, forward)
    tan = math.tan(math.radians(fov_y) / 2.0)
    c = np.arange(width)
    r = np.arange(height)
    ndc_x = ((c + 0.5) / width * 2.0 - 1.0) * tan * width / height
    ndc_y = (1.0 - (r + 0.5) / height * 2.0) * tan
    d = forward + ndc_x[None, :, None] * right + ndc_y[:, None, None] * up2
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def camera_rays(camera) -> tuple[np.ndarray, np.ndarray]:
    """(eye (3,), directions (H, W, 3)) of a waveiso.Camera, computed here."""
    return (np.asarray(camera.eye, dtype=np.float64),
            pixel_rays(camera.eye, camera.target, camera.up, camera.fov_y, camera.width, camera.height))


def to_index(points: np.ndarray, spacing, origin) -> np.ndarray:
    return (np.asarray(points) - np.asarray(origin)) / np.asarray(spacing)


def grid_xyz(shape: tuple[int, int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Index coordinates x, y, z of every sample of an (nz, ny, nx) array."""
    z, y, x = np.meshgrid(*(np.arange(n, dtype=np.float64) for n in shape), indexing="ij")
    return x, y, z


def r2_field(shape: tuple[int, int, int], centre) -> np.ndarray:
    """F_i = |i - c|^2 in index space. As a B-spline of degree 2 or 3 it is |x - c|^2 + (d+1)/4
    exactly wherever a cell reads no clamped coefficient: each axis adds the variance (d+1)/12
    of the centred B-spline (DESIGN §1)."""
    x, y, z = grid_xyz(shape)
    cx, cy, cz = centre
    return (x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2


def r2_iso(radius: float, degree: int) -> float:
    """The isovalue at which the r^2 field of degree 2 or 3 is the sphere of this radius."""
    assert degree in (2, 3)
    return radius * radius + (degree + 1) / 4.0


def sphere_depth(eye, dirs, centre, radius: float, spacing, origin) -> tuple[np.ndarray, np.ndarray]:
    """First hit at t >= 0 of the world rays eye + t dirs with the index-space sphere
    |x - centre| = radius (an ellipsoid in world space for anisotropic spacing); +inf where
    none. Also returns the grazing margin: the ray's closest approach to the centre minus the
    radius, in index units (negative: the ray passes inside), which says how tangential a ray is."""
    o = to_index(eye, spacing, origin) - np.asarray(centre)
    d = np.asarray(dirs) / np.asarray(spacing)
    a = np.einsum("...i,...i", d, d)
    b = 2.0 * np.einsum("...i,i", d, o)
    c = o @ o - radius * radius
    disc = b * b - 4.0 * a * c
    root = np.sqrt(np.maximum(disc, 0.0))
    t0, t1 = (-b - root) / (2.0 * a), (-b + root) / (2.0 * a)
    t = np.where(t0 >= 0, t0, t1)
    t = np.where((disc >= 0) & (t >= 0), t, np.inf)
    closest = o + (-b / (2.0 * a))[..., None] * d
    return t, np.linalg.norm(closest, axis=-1) - radius


def sphere_normals(eye, dirs, depth, centre, spacing, origin) -> np.ndarray:
    """Unit world gradient of F(X) = |(X - origin)/s - c|^2, i.e. 2 (x - c) / s normalised, at
    the points eye + depth dirs (where depth is finite; NaN elsewhere)."""
    hit = np.asarray(eye) + np.where(np.isfinite(depth), depth, np.nan)[..., None] * dirs
    g = 2.0 * (to_index(hit, spacing, origin) - np.asarray(centre)) / np.asarray(spacing)
    return g / np.linalg.norm(g, axis=-1, keepdims=True)


def box_entry(eye, dirs, lo, hi) -> np.ndarray:
    """Distance along each unit world ray to where it enters the box [lo, hi] (0 for an eye
    inside it), +inf where it misses the box."""
    eye = np.asarray(eye, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        ta = (np.asarray(lo) - eye) / dirs
        tb = (np.asarray(hi) - eye) / dirs
    t_near = np.nanmax(np.minimum(ta, tb), axis=-1)
    t_far = np.nanmin(np.maximum(ta, tb), axis=-1)
    t_near = np.maximum(t_near, 0.0)
    return np.where(t_near <= t_far, t_near, np.inf)


def field(volume: np.ndarray, points_xyz: np.ndarray, degree: int) -> np.ndarray:
    """The B-spline field (DESIGN §1) at index-space points (..., 3), by scipy."""
    flat = np.asarray(points_xyz).reshape(-1, 3)
    values = map_coordinates(volume, flat[:, ::-1].T, order=degree, prefilter=False, mode="nearest")
    return values.reshape(np.shape(points_xyz)[:-1])


def dense_first_hit(volume: np.ndarray, eye_index: np.ndarray, dirs_index: np.ndarray, iso: float, degree: int,
                    step: float = 0.02, bisections: int = 40) -> np.ndarray:
    """First crossing of the field through iso along index-space rays eye + t d (t >= 0, d as
    given: t is in the caller's units), found by sampling every `step` (in t) inside the box and
    bisecting the first sign change; +inf where no sample pair changes sign. Misses crossings
    that enter and leave between two samples (features thinner than the step)."""
    n = dirs_index.shape[0]
    hi = np.array(volume.shape[::-1], dtype=np.float64) - 1.0
    with np.errstate(divide="ignore", invalid="ignore"):
        ta = (0.0 - eye_index) / dirs_index
        tb = (hi - eye_index) / dirs_index
    t0 = np.maximum(np.nanmax(np.minimum(ta, tb), axis=1), 0.0)
    t1 = np.nanmin(np.maximum(ta, tb), axis=1)
    out = np.full(n, np.inf)
    for i in np.flatnonzero(t0 < t1):
        ts = np.append(np.arange(t0[i], t1[i], step), t1[i])
        pts = np.clip(eye_index + ts[:, None] * dirs_index[i], 0.0, hi)
        f = field(volume, pts, degree) - iso
        change = np.flatnonzero((f[:-1] > 0) != (f[1:] > 0))
        zero = np.flatnonzero(f == 0)
        if len(zero) and (not len(change) or zero[0] <= change[0]):
            out[i] = ts[zero[0]]
            continue
        if not len(change):
            continue
        k = change[0]
        a, b, fa = ts[k], ts[k + 1], f[k]
        for _ in range(bisections):
            m = 0.5 * (a + b)
            fm = field(volume, np.clip(eye_index + m * dirs_index[i], 0.0, hi)[None], degree)[0] - iso
            if (fm > 0) == (fa > 0):
                a, fa = m, fm
            else:
                b = m
        out[i] = 0.5 * (a + b)
    return out
