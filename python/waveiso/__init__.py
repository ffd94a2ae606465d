"""waveiso: exact isosurface ray casting of voxel volumes (Steinberger & Grabner).

Volume files (``waveiso.formats``): ``load(path)`` reads raw, NRRD, NIfTI, TIFF stacks,
.npy/.npz, MetaImage and VTK .vti files, Zarr stores, HDF5 files and DICOM series as a
``Volume`` with the header's spacing and origin;
``read_file(path)`` gives the samples, spacing and origin (a ``VolumeFile``) without building one.

The renderer (``waveiso.render``): ``Volume`` (a numpy array of shape (nz, ny, nx) with spacing
and origin), ``Camera`` (a pinhole camera; ``Camera.framing`` gives a default view of a volume),
``Renderer`` (octrees per degree, the CPU and CUDA renderers) whose ``render`` returns a
``Frame`` with depth, normal, image and stats; ``backends()`` lists the backends that this build
and machine can run ("cpu", and "cuda" with a GPU).

Single algebraic surfaces (``waveiso.surface``, paper §4.1): ``AlgebraicSurface(formula or
coefficients, box=...)`` renders {f = 0} in a box into the same ``Frame``, by our method or by the
frustum form [RS08]; ``parse_polynomial`` (``waveiso.polynomial``) reads formulas safely.

The algebraic core underneath: the B-spline field of a volume (``evaluate``), the composition of
a cell's polynomial with a ray segment (``compose``), the four first-root finders
(``first_root``) and both in one timed loop (``solve_cells``). Points are (x, y, z) in index
space.

Modules beside these: ``waveiso.cells`` (cell lookup and coefficient gathering in numpy),
``waveiso.field`` (``evaluate``), ``waveiso.algebra`` (``compose``, ``first_root``,
``solve_cells``), ``waveiso.volumes`` (synthetic volumes: C60, Marschner-Lobb),
``waveiso.raw`` and ``waveiso.files`` (volume files), ``waveiso.info`` (``waveiso info``),
``waveiso.image`` (PNG), ``waveiso.demo`` and ``waveiso.cli`` (the ``waveiso`` command).
"""

from waveiso._core import (
    COMPOSITIONS,
    DEGREES,
    HIT,
    INVALID,
    MAX_ITERATIONS,
    MAX_THREADS,
    MISS,
    ROOT_FINDERS,
    __version__,
    build_info,
)
from waveiso.algebra import compose, first_root, solve_cells
from waveiso.field import evaluate
from waveiso.formats import FormatWarning, VolumeFile, load, read_file
from waveiso.info import suggest_isovalues
from waveiso.polynomial import PolynomialSyntaxError, parse_polynomial
from waveiso.render import (
    MAX_IMAGE_SIDE,
    METHODS,
    NO_LEVEL,
    BackendUnavailableError,
    Camera,
    Frame,
    IsoAtRangeEndWarning,
    IsoOutsideRangeWarning,
    IsoValueWarning,
    Renderer,
    Volume,
    backends,
    render_defaults,
    view_direction,
)
from waveiso.surface import SURFACE_COMPOSITIONS, SURFACE_METHODS, AlgebraicSurface

__all__ = [
    "AlgebraicSurface",
    "PolynomialSyntaxError",
    "SURFACE_COMPOSITIONS",
    "SURFACE_METHODS",
    "parse_polynomial",
    "FormatWarning",
    "VolumeFile",
    "load",
    "read_file",
    "COMPOSITIONS",
    "DEGREES",
    "HIT",
    "INVALID",
    "MAX_IMAGE_SIDE",
    "MAX_ITERATIONS",
    "MAX_THREADS",
    "METHODS",
    "MISS",
    "NO_LEVEL",
    "ROOT_FINDERS",
    "BackendUnavailableError",
    "Camera",
    "Frame",
    "IsoAtRangeEndWarning",
    "IsoOutsideRangeWarning",
    "IsoValueWarning",
    "Renderer",
    "Volume",
    "__version__",
    "backends",
    "build_info",
    "compose",
    "evaluate",
    "first_root",
    "render_defaults",
    "solve_cells",
    "suggest_isovalues",
    "view_direction",
]
