"""The isosurface renderer: ``Volume``, ``Camera``, ``Renderer`` and the ``Frame`` it returns.

    import numpy as np, waveiso
    volume = waveiso.Volume(samples, spacing=(1, 1, 2))          # samples: (nz, ny, nx) array
    camera = waveiso.Camera.framing(volume, width=640, height=480)  # or Camera(eye=..., ...)
    frame = waveiso.Renderer(volume, degree=3).render(camera, iso=51)
    frame.depth, frame.normal, frame.image, frame.stats          # numpy arrays and a dict
    frame.save("bucky.png")

Conventions (DESIGN §1): sample (i, j, k) of an array of shape (nz, ny, nx) sits at world point
origin + (i*sx, j*sy, k*sz); the field is the uniform B-spline of degree 1, 2 or 3 whose
coefficients are the samples, on the box [0, n-1] per axis. A pixel's depth is the world
distance from the eye along its unit ray to the first point where the field equals the
isovalue, +inf where there is none. Normals are unit world-space gradients (towards increasing
values). The eye may be inside the volume.

Camera.framing: the default view of a volume. It looks at the centre of the volume's box from
DEFAULT_VIEW_DIRECTION (front, right and above with z up: azimuth -55 degrees from +x, 30
degrees elevation; view_direction gives the direction of any other azimuth and elevation), with
z up (y up when looking along z), and puts the eye at the distance where the box's bounding
sphere just fits in the narrower of the two fields of view.
"""

from __future__ import annotations

import base64
import html
import math
import numbers
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from waveiso import _core, _memory
from waveiso.formats import FormatWarning
from waveiso.image import composite, encode_png, write_files

__all__ = [
    "DEFAULT_AZIMUTH",
    "DEFAULT_ELEVATION",
    "DEFAULT_FOV_Y",
    "DEFAULT_UP",
    "DEFAULT_VIEW_DIRECTION",
    "MAX_IMAGE_SIDE",
    "METHODS",
    "BackendUnavailableError",
    "Camera",
    "Frame",
    "IsoAtRangeEndWarning",
    "IsoOutsideRangeWarning",
    "IsoValueWarning",
    "Renderer",
    "Volume",
    "backends",
    "render_defaults",
    "view_direction",
]

Volume = _core.Volume
MAX_IMAGE_SIDE: int = _core.MAX_IMAGE_SIDE
NO_LEVEL: int = _core.NO_LEVEL  # Frame.level where the ray missed
METHODS: tuple[str, ...] = _core.METHODS
_BACKENDS = ("cpu", "cuda")

DEFAULT_UP = (0.0, 0.0, 1.0)
DEFAULT_FOV_Y = 30.0
DEFAULT_AZIMUTH, DEFAULT_ELEVATION = -55.0, 30.0  # degrees: the default view's direction

_NO_PICKLE = ("cannot pickle a waveiso.{}: it holds the samples in native memory; pass the numpy array, "
              "spacing and origin to other processes and build the Volume and Renderer there")


def _refuse_pickle(self: Any) -> None:
    raise TypeError(_NO_PICKLE.format(type(self).__name__))


Volume.__reduce__ = _refuse_pickle  # else pickle's own "cannot pickle 'Volume' object", without the way out


class BackendUnavailableError(RuntimeError, ValueError):
    """A known backend that this build or machine cannot run (e.g. "cuda" without CUDA)."""


class IsoValueWarning(UserWarning):
    """The isovalue makes a degenerate surface (the subclasses say how); the frame is rendered."""


class IsoOutsideRangeWarning(IsoValueWarning):
    """The isovalue lies outside the volume's value range: the surface, and the image, are empty."""


class IsoAtRangeEndWarning(IsoValueWarning):
    """The isovalue is the volume's smallest or largest value: wherever the samples all equal it
    (a background of zeros, a saturated region), every point is on the surface, so such regions
    are drawn as solids."""


def backends() -> tuple[str, ...]:
    """The backends this build and this machine can render with: ("cpu",), or ("cpu", "cuda")
    when the build has the CUDA backend and a GPU it runs on is present (probed once)."""
    return ("cpu", "cuda") if _core.cuda_status()["available"] else ("cpu",)


def _require_backend(backend: str) -> str:
    name = _name("backend", backend, "cpu").lower()
    if name not in _BACKENDS:
        raise ValueError(f"backend: expected one of {', '.join(repr(b) for b in _BACKENDS)}, got {backend!r}")
    if name == "cuda" and name not in backends():
        raise BackendUnavailableError(f"CUDA backend not available: {_core.cuda_status()['reason']}")
    return name


# ---- argument checks (messages name the argument, the rule and the value found) ----------------

def _vec3(name: str, value: Any) -> tuple[float, float, float]:
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected 3 numbers (x, y, z), got {value!r}") from None
    if array.shape != (3,):
        raise ValueError(f"{name}: expected 3 numbers (x, y, z), got {value!r}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: expected 3 finite numbers (x, y, z), got {value!r}")
    return (float(array[0]), float(array[1]), float(array[2]))


def _real(name: str, value: Any) -> float:
    if isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in "iuf":
        value = value[()]  # a 0-d array (what some numpy functions return): its number
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a number, got {value!r}")
    try:
        return float(value)
    except OverflowError:  # an int (or Fraction) beyond float's range; its repr may be huge
        sign = "-" if value < 0 else ""
        raise ValueError(f"{name}: expected a finite number, got one too large for a float "
                         f"(about {sign}1e+{math.floor(math.log10(abs(int(value))))})") from None


def view_direction(azimuth: float, elevation: float,
                   up: tuple[float, float, float] = DEFAULT_UP) -> tuple[float, float, float]:
    """The unit direction from a target towards an eye that is `azimuth` degrees about the `up`
    axis (counter-clockwise seen from above; 0 is towards +x, or towards +y where up lies within
    25 degrees of the x axis) and `elevation` degrees above the plane normal to `up`:
    Camera.framing's `direction`. With z up, azimuth -90 looks at the volume's front (from -y)
    and elevation 90 from straight above."""
    a, e = _real("azimuth", azimuth), _real("elevation", elevation)
    if not (math.isfinite(a) and -90.0 <= e <= 90.0):
        raise ValueError(f"view direction: expected a finite azimuth and an elevation in [-90, 90] degrees, "
                         f"got {azimuth!r}, {elevation!r}")
    u = np.array(_vec3("up", up))
    if not np.any(u):
        raise ValueError(f"up: expected a non-zero vector, got {up!r}")
    u /= np.max(np.abs(u))  # first, so that the length of (1e308, 1e308, 0) does not overflow
    u /= np.linalg.norm(u)
    axis = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < math.cos(math.radians(25.0)) else np.array([0.0, 1.0, 0.0])
    first = axis - np.dot(axis, u) * u  # azimuth 0: that axis, in the plane normal to up
    first /= np.linalg.norm(first)
    second = np.cross(u, first)
    a, e = math.radians(a), math.radians(e)
    d = math.cos(e) * (math.cos(a) * first + math.sin(a) * second) + math.sin(e) * u
    return (float(d[0]), float(d[1]), float(d[2]))


DEFAULT_VIEW_DIRECTION = view_direction(DEFAULT_AZIMUTH, DEFAULT_ELEVATION)


def _integer(name: str, value: Any, what: str = "an integer") -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name}: expected {what}, got {value!r}")
    return int(value)


def _optional(name: str, value: Any, kind: type) -> Any:
    if value is None:
        return None
    return _integer(name, value) if kind is int else _real(name, value)


def _name(name: str, value: Any, example: str) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected a name such as '{example}', got {value!r}")
    return value


# ---- float32 arithmetic -------------------------------------------------------------------------
# The core converts the samples to float32 once (Volume) and computes every frame in float32; the
# isovalue is rounded to float32 as well (stats["iso"] is the value used). uint8, uint16 and int16
# samples are exact in float32. float64 samples that float32 cannot hold at all are refused by
# Volume; those it resolves coarsely are warned about (the rules and the advice are one place:
# src/core/float32_precision.h).

def _warn_float32_precision(volume: Volume) -> None:
    """A FormatWarning where float32 resolves the samples of a float64 volume coarsely."""
    if volume._precision_note:
        warnings.warn(volume._precision_note, FormatWarning, stacklevel=3)


def _iso_warning(volume: Volume, iso: float) -> IsoValueWarning | None:
    """The warning that Renderer.render gives for rendering `volume` at `iso` (a finite number or
    ±inf), None where the isovalue needs none."""
    lo, hi = volume.value_range
    with np.errstate(over="ignore"):  # beyond float32's range: inf, outside the range as it should be
        used = float(np.float32(iso))  # what the core compares with the samples, as they are: float32
    if not lo <= used <= hi:
        return IsoOutsideRangeWarning(f"iso {iso:g} is outside the volume's value range [{lo:g}, {hi:g}]: the surface "
                                      f"is empty")
    if lo == hi:
        return IsoAtRangeEndWarning(f"iso {iso:g} is the value of every sample: the whole box is on the surface and "
                                    f"is drawn as a solid")
    if used in (lo, hi):
        return IsoAtRangeEndWarning(f"iso {iso:g} is the volume's {'smallest' if used == lo else 'largest'} value: "
                                    f"regions where the samples all equal it are drawn as solids; choose a value "
                                    f"between {lo:g} and {hi:g} (waveiso info suggests some)")
    return None


# ---- frame memory -------------------------------------------------------------------------------

# What a frame holds per pixel: float32 depth, three float32 normal components, RGBA8, the level byte.
_FRAME_BYTES_PER_PIXEL = 4 + 12 + 4 + 1


def _check_frame_memory(camera: Camera) -> None:
    """A MemoryError, naming the size, for a frame whose buffers alone exceed the available
    memory: rendering it would not fail cleanly, as Linux kills a process that fills the memory
    rather than refuse it the allocation."""
    needed = camera.width * camera.height * _FRAME_BYTES_PER_PIXEL
    available = _memory.available()
    if available is not None and needed > available:
        raise MemoryError(f"a {camera.width}x{camera.height} frame needs {needed / 2**20:,.1f} MiB for its depth, "
                          f"normals, colours and levels, but only {max(available, 0) / 2**20:,.1f} MiB of memory "
                          f"is available: render a smaller image")


# ---- camera -------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Camera:
    """A pinhole camera (DESIGN §1): eye, target and up in world coordinates, vertical field of
    view fov_y in degrees, width x height pixels.

    Pixel (row r, column c), row 0 at the top, shoots its centre ray
    dir = normalize(forward + ndc_x right + ndc_y up') with ndc_x = ((c + 0.5)/W 2 - 1) tan(fov_y/2) W/H,
    ndc_y = (1 - (r + 0.5)/H 2) tan(fov_y/2), right = normalize(forward x up), up' = right x forward.
    ValueError for a degenerate camera (eye = target, up parallel to the view direction, fov_y
    outside (0, 180), an image side outside 1..MAX_IMAGE_SIDE, an eye so far from the target
    that their distance overflows).
    """

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float] = DEFAULT_UP
    fov_y: float = DEFAULT_FOV_Y
    width: int = 640
    height: int = 480

    def __post_init__(self) -> None:
        for name in ("eye", "target", "up"):
            object.__setattr__(self, name, _vec3(name, getattr(self, name)))
        object.__setattr__(self, "fov_y", _real("fov_y", self.fov_y))
        if not 0.0 < self.fov_y < 180.0:
            raise ValueError(f"fov_y: expected a field of view in (0, 180) degrees, got {self.fov_y:g}")
        for name in ("width", "height"):
            pixels = _integer(name, getattr(self, name), "an integer number of pixels")
            if not 1 <= pixels <= MAX_IMAGE_SIDE:
                raise ValueError(f"{name}: expected 1..{MAX_IMAGE_SIDE} pixels, got {pixels}")
            object.__setattr__(self, name, pixels)
        # The core measures lengths in double precision: an overflowing length would make it see
        # a zero direction and report up as parallel to it.
        view = [t - e for t, e in zip(self.target, self.eye)]  # Python floats: inf on overflow, no warning
        if not math.isfinite(sum(v * v for v in view)):
            raise ValueError(f"camera: the distance from eye to target overflows in double precision "
                             f"(eye {self.eye}, target {self.target}): bring them closer together")
        if not math.isfinite(sum(u * u for u in self.up)):
            raise ValueError(f"up: its length overflows in double precision, got {self.up}")
        problem = _core.camera_problem(self.eye, self.target, self.up, self.fov_y, self.width, self.height)
        if problem is not None:
            raise ValueError(f"camera: {problem}")

    @classmethod
    def framing(cls, volume: Volume, width: int = 640, height: int = 480, fov_y: float = DEFAULT_FOV_Y,
                direction: tuple[float, float, float] = DEFAULT_VIEW_DIRECTION,
                up: tuple[float, float, float] = DEFAULT_UP, radius: float | None = None) -> Camera:
        """The default view of a volume (or of a waveiso.AlgebraicSurface's box): looking at the
        centre of its box from `direction` (pointing from the centre towards the eye), at the
        distance where the box's bounding sphere (or the sphere of `radius` world units around
        the box's centre) just fits in the narrower field of view. If `up` is (nearly) parallel
        to `direction`, y (or x) is used as up instead."""
        from waveiso.surface import AlgebraicSurface  # a late import: surface.py imports this module

        if not isinstance(volume, (Volume, AlgebraicSurface)):
            raise TypeError(f"volume: expected a waveiso.Volume or waveiso.AlgebraicSurface, "
                            f"got {type(volume).__name__}")
        fov = _real("fov_y", fov_y)
        if not 0.0 < fov < 180.0:
            raise ValueError(f"fov_y: expected a field of view in (0, 180) degrees, got {fov}")
        d = np.array(_vec3("direction", direction))
        if not np.linalg.norm(d) > 0:
            raise ValueError(f"direction: expected a non-zero vector, got {direction!r}")
        d /= np.linalg.norm(d)
        lo, hi = (np.array(corner) for corner in volume.bounds)
        centre = (lo + hi) / 2.0
        if radius is None:
            radius = float(np.linalg.norm(hi - lo)) / 2.0
        elif not _real("radius", radius) > 0:
            raise ValueError(f"radius: expected a number > 0, got {radius!r}")
        w = _integer("width", width, "an integer number of pixels")
        h = _integer("height", height, "an integer number of pixels")
        half_y = math.radians(fov) / 2.0
        half_x = math.atan(math.tan(half_y) * w / h) if w > 0 and h > 0 else half_y
        distance = radius / math.sin(min(half_x, half_y))
        up_vector = np.array(_vec3("up", up))
        for candidate in (up_vector, np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0])):
            norm = np.linalg.norm(candidate)
            if norm > 0 and np.linalg.norm(np.cross(d, candidate / norm)) > 1e-3:
                up_vector = candidate
                break
        return cls(eye=tuple(centre + distance * d), target=tuple(centre), up=tuple(up_vector), fov_y=fov,
                   width=w, height=h)

    def directions(self) -> np.ndarray:
        """Unit world-space direction of every pixel's centre ray, float64 (H, W, 3)."""
        eye, target, up = (np.array(v) for v in (self.eye, self.target, self.up))
        forward = (target - eye) / np.linalg.norm(target - eye)
        right = np.cross(forward, up)
        right /= np.linalg.norm(right)
        true_up = np.cross(right, forward)
        scale_y = math.tan(math.radians(self.fov_y) / 2.0)
        scale_x = scale_y * self.width / self.height
        ndc_x = ((np.arange(self.width) + 0.5) / self.width * 2.0 - 1.0) * scale_x
        ndc_y = (1.0 - (np.arange(self.height) + 0.5) / self.height * 2.0) * scale_y
        d = forward + ndc_x[None, :, None] * right + ndc_y[:, None, None] * true_up
        return d / np.linalg.norm(d, axis=-1, keepdims=True)


# ---- frame --------------------------------------------------------------------------------------

# Level tints of Frame.level_image(): RGB factors for levels 0, 1, 2, ... (the last repeats).
_LEVEL_COLOURS = np.array([[1.0, 1.0, 1.0], [0.45, 0.65, 1.0], [0.45, 1.0, 0.55], [1.0, 0.95, 0.35],
                           [1.0, 0.55, 0.3], [1.0, 0.35, 0.6], [0.7, 0.4, 1.0]], dtype=np.float32)
LEVEL_COLOUR_NAMES = ("grey", "blue", "green", "yellow", "orange", "pink", "violet")  # their names, for a legend


class Frame:
    """One rendered image.

    Attributes:
        depth: float32 (H, W), world distance from the eye to the first hit, +inf on a miss.
        normal: float32 (H, W, 3), unit world-space normal (towards increasing values), 0 on a miss.
        image: uint8 (H, W, 4), shaded RGBA (Blinn-Phong, headlight); alpha 0 on a miss.
        level: uint8 (H, W), the wavelet level whose cells the ray hit (0: full resolution;
            NO_LEVEL = 255 on a miss); level_image() shows it in colour.
        stats: dict: render_ms, rays, hits, threads, degree, method, composition, rootfinder,
            octree_build_ms, bytes_per_voxel, ... (see Renderer.render).
        camera, iso: what was rendered.
    The arrays are numpy views of the renderer's own buffers (no copies).
    """

    __slots__ = ("camera", "depth", "image", "iso", "level", "normal", "stats")

    def __init__(self, depth: np.ndarray, normal: np.ndarray, image: np.ndarray, level: np.ndarray, stats: dict,
                 camera: Camera, iso: float) -> None:
        self.depth, self.normal, self.image, self.level, self.stats = depth, normal, image, level, stats
        self.camera, self.iso = camera, iso

    @property
    def mask(self) -> np.ndarray:
        """bool (H, W): where a ray hit the surface."""
        return np.isfinite(self.depth)

    def png(self, background: tuple[float, float, float] | None = None) -> bytes:
        """The image as PNG bytes: RGBA, or RGB over `background` (3 numbers in [0, 1])."""
        return encode_png(self.image if background is None else composite(self.image, background))

    def save(self, path: str | Path, background: tuple[float, float, float] | None = None) -> Path:
        """Write the image as a PNG file (whole or not at all); returns the path. Transparent
        where rays miss, unless a `background` colour (3 numbers in [0, 1]) is given."""
        path = Path(path)
        if path.suffix.lower() != ".png":
            raise ValueError(f"path: expected a .png file name, got {str(path)!r}")
        if not path.parent.is_dir():
            raise ValueError(f"path: folder {path.parent} does not exist")
        write_files({path: self.png(background)})
        return path

    def level_image(self) -> np.ndarray:
        """uint8 (H, W, 4): the shaded image tinted by the wavelet level of each hit (level 0,
        full resolution, keeps its grey; coarser levels turn blue, green, yellow, red, ...), the
        multiresolution counterpart of the paper's Figure 1 overlay."""
        out = self.image.copy()
        hit = self.level != NO_LEVEL
        tint = _LEVEL_COLOURS[np.minimum(self.level, len(_LEVEL_COLOURS) - 1)]
        shade = self.image[..., :3].astype(np.float32) / 255.0
        out[..., :3] = np.where(hit[..., None], np.clip(shade * tint * 255.0, 0, 255), out[..., :3]).astype(np.uint8)
        return out

    def _repr_png_(self) -> bytes:  # Jupyter and IPython show frames as images
        return self.png()

    def _repr_html_(self) -> str:  # Jupyter prefers this one: the image with its figures below
        data = base64.b64encode(self.png()).decode("ascii")
        return (f'<figure style="margin:0"><img src="data:image/png;base64,{data}" alt="waveiso frame">'
                f'<figcaption style="font:12px monospace">{html.escape(repr(self))}</figcaption></figure>')

    def __repr__(self) -> str:
        s = self.stats
        return (f"<waveiso.Frame {s['width']}x{s['height']} iso={self.iso:g} degree={s['degree']} "
                f"method={s['method']}: {s['hits']} hits, {s['render_ms']:.1f} ms>")


# ---- renderer -----------------------------------------------------------------------------------

class Renderer:
    """Renders isosurfaces of one volume.

    Renderer(volume, degree=3, *, threads=0, leaf_cells=None, levels=None)

    Args:
        volume: a waveiso.Volume (a numpy array is wrapped with unit spacing). A float64
            volume that float32, the core's arithmetic, resolves in fewer than 2^16 steps across
            its value range gives a FormatWarning (the surface is quantised).
        degree: B-spline degree used by default: 1 tri-linear, 2 tri-quadratic, 3 tri-cubic.
        threads: threads of the CPU renderer, 0 for every core (the CUDA backend runs one GPU
            thread per pixel).
        leaf_cells: octree leaf size b (cells per leaf and axis, 1..64) of every frame; None:
            the defaults, chosen by measurement for each kind of frame: render_defaults()
            ["leaf_cells"] for single-resolution frames, ["lod_leaf_cells"] for lod frames.
        levels: wavelet levels of the multiresolution hierarchy (paper §3.5) that
            render(..., lod=ε) uses; None: until the coarsest level is about one chunk of
            8^3 nodes; 0: none. At most log2(longest side - 1).

    The min/max octree of a degree is built on the first render that needs it and cached
    (stats report octree_build_ms and whether this render built it); build() builds it ahead.
    So is the wavelet hierarchy of a degree, on the first render with a lod (stats report
    hierarchy_build_ms); consecutive lod frames reconstruct only what changed. With
    backend="cuda" the volume and that octree are uploaded to the GPU on the first render of the
    degree and kept there.
    Builds and renders release the GIL; one Renderer renders one frame at a time. A Renderer,
    like its Volume, cannot be pickled (TypeError): pass the samples to other processes instead.
    """

    __reduce__ = _refuse_pickle

    def __init__(self, volume: Volume | np.ndarray, degree: int = 3, *, threads: int = 0,
                 leaf_cells: int | None = None, levels: int | None = None) -> None:
        if isinstance(volume, np.ndarray):
            volume = Volume(volume)
        if not isinstance(volume, Volume):
            raise TypeError(f"volume: expected a waveiso.Volume or a numpy array, got {type(volume).__name__}")
        _warn_float32_precision(volume)
        defaults = _core.render_defaults()
        self.volume = volume
        if leaf_cells is None:
            plain_cells, lod_cells = defaults["leaf_cells"], defaults["lod_leaf_cells"]
        else:
            plain_cells = lod_cells = _integer("leaf_cells", leaf_cells)
        self._impl = _core.Renderer(volume, _integer("degree", degree), _integer("threads", threads),
                                    plain_cells, lod_cells, _optional("levels", levels, int))

    @property
    def degree(self) -> int:
        return self._impl.degree

    @property
    def levels(self) -> int:
        """Wavelet levels of the hierarchy that render(..., lod=ε) uses (0: none)."""
        return self._impl.levels

    @property
    def threads(self) -> int:
        return self._impl.threads

    @property
    def leaf_cells(self) -> int:
        """Octree leaf size b of single-resolution frames."""
        return self._impl.leaf_cells

    @property
    def lod_leaf_cells(self) -> int:
        """Octree leaf size b of lod frames (their traversal octree)."""
        return self._impl.lod_leaf_cells

    def build(self, degree: int | None = None) -> dict:
        """Build the octree of `degree` (default: the renderer's) now unless it is cached;
        returns octree_build_ms, octree_bytes, volume_bytes, bytes_per_voxel, ..."""
        return self._impl.build(_optional("degree", degree, int))

    def render(self, camera: Camera, iso: float, rootfinder: str = "lr81", composition: str = "sb2",
               method: str = "exact", backend: str = "cpu", *, degree: int | None = None,
               threads: int | None = None, iterations: int | None = None, tolerance: float | None = None,
               sampling_step: float | None = None, bisections: int | None = None,
               lod: float | None = None) -> Frame:
        """Render the isosurface {field = iso} as seen by `camera`.

        Args:
            camera: a waveiso.Camera.
            iso: the isovalue, rounded to float32 like the samples (stats["iso"] is the value
                used). Outside the volume's value range the surface is empty: the frame is empty
                and an IsoOutsideRangeWarning is issued; at its smallest or largest value, an
                IsoAtRangeEndWarning (regions of that value are drawn as solids).
            rootfinder: "lr81" (default), "mr07", "rf" or "sturm" (paper Table 2).
            composition: "sb2" (default), "sb1", "sb0", "pf" or "naive" (paper Table 1).
            method: "exact" (compose + first root, the paper's method) or "sampling" (the
                [SH05]/[HSS*05] baseline: fixed steps of `sampling_step` voxels along the ray,
                the first sign change refined by `bisections` bisection steps).
            backend: "cpu" or "cuda" (see backends()); "cuda" where it cannot run raises
                BackendUnavailableError saying why (not compiled in, no driver, no device).
            degree: override the renderer's degree for this frame.
            threads: override the renderer's thread count (the pool is rebuilt once); CPU only.
            iterations, tolerance: root-finder accuracy; tolerance > 0 iterates until the
                cell-local error estimate is below it, tolerance = 0 runs `iterations` steps.
            sampling_step, bisections: the sampling method's step (voxels of the smallest
                spacing) and refinement. The march also samples where the ray leaves each
                octree leaf it visits, so steps longer than a leaf (leaf_cells) change little.
            lod: None renders the volume at full resolution directly. A number ε >= 0 renders
                the view-dependent wavelet reconstruction (paper §3.5): a chunk of the hierarchy
                is refined where it may hold the isovalue and the diameter of its nodes (cells of
                its level) over its distance from the eye exceeds ε (the paper's s / c > ε);
                ε = 0 refines everything (full resolution, through the hierarchy). The surface stays continuous at every ε. With backend="cuda" the
                gathers and the frame run on the device (SB2 or sampling), activation, the
                plan and the octree's min/max on the host.
        Defaults of iterations .. bisections: render_defaults().

        Returns:
            A Frame; frame.stats holds render_ms, rays, hits, mrays_per_s, threads, degree,
            method, composition, rootfinder, iterations, tolerance, sampling_step, bisections,
            leaf_cells (of a lod frame: its traversal octree's), volume_build_ms,
            octree_build_ms, octree_built, volume_bytes, octree_bytes, scene_bytes,
            bytes_per_voxel, width, height, iso, backend, levels,
            lod; with backend="cpu" also cpu_isa ("avx2" where the tile loop ran its AVX2
            twin, "baseline" otherwise; the same frame either way); with a lod also
            reconstruct_ms, chunks_total, chunks_active, active_fraction, chunks_reconstructed,
            chunks_valid, chunk, hierarchy_build_ms, hierarchy_built, hierarchy_bytes,
            reconstruction_bytes (bytes_per_voxel then counts the hierarchy
            and the reconstruction buffers instead of the octree); with backend="cuda" also
            device, kernel_ms, download_ms (render_ms is their sum as the host sees it),
            device_scene_bytes, and scene_uploaded and upload_ms (without a lod) or
            reconstruct_kernel_ms and reconstruct_transfer_ms (with one).
        """
        backend = _require_backend(backend)
        exact = isinstance(method, str) and method.lower() == "exact"
        if backend == "cuda" and exact and isinstance(composition, str):
            compiled = _core.cuda_status()["compositions"]
            if composition.lower() in _core.COMPOSITIONS and composition.lower() not in compiled:
                raise BackendUnavailableError(
                    f"composition: this build's CUDA backend has kernels for {', '.join(compiled)} only, got "
                    f"{composition!r} (pip builds compile SB2 alone; pass -C cmake.define.WAVEISO_CUDA_KERNELS=all)")
        if not isinstance(camera, Camera):
            raise TypeError(f"camera: expected a waveiso.Camera, got {type(camera).__name__}")
        iso = _real("iso", iso)
        if math.isnan(iso):
            raise ValueError("iso: expected a number, got nan")
        problem = _iso_warning(self.volume, iso)
        if problem is not None:
            warnings.warn(problem, stacklevel=2)
        # The frame's memory is checked by the core's call back, after it has checked the
        # arguments: a bad argument is what the caller hears of, not a frame too large.
        depth, normal, image, level, stats = self._impl.render(
            camera.eye, camera.target, camera.up, camera.fov_y, camera.width, camera.height, iso,
            _name("rootfinder", rootfinder, "lr81"), _name("composition", composition, "sb2"),
            _name("method", method, "exact"), _optional("degree", degree, int),
            _optional("iterations", iterations, int), _optional("tolerance", tolerance, float),
            _optional("sampling_step", sampling_step, float), _optional("bisections", bisections, int),
            _optional("threads", threads, int), _optional("lod", lod, float), backend,
            lambda: _check_frame_memory(camera))
        return Frame(depth, normal, image, level, stats, camera, iso)

    def __repr__(self) -> str:
        return (f"<waveiso.Renderer degree={self.degree} leaf_cells={self.leaf_cells} "
                f"lod_leaf_cells={self.lod_leaf_cells} levels={self.levels} "
                f"of {self.volume!r}>")


def render_defaults() -> dict:
    """Defaults of Renderer.render's accuracy knobs and of the octree leaf sizes (leaf_cells of
    single-resolution frames, lod_leaf_cells of lod frames)."""
    return _core.render_defaults()
