"""Zarr stores and HDF5 files: volume files that hold a tree of named arrays (HDF5 calls them
datasets) in groups, of which one is the volume. waveiso.formats imports the library (zarr,
h5py) and calls read_zarr or read_hdf5 with it; this module chooses the array and its geometry.

Which array. ``dataset`` (a path inside the file such as "images/raw"; None: the root) names an
array or a group. An array is the volume (3-D, (nz, ny, nx), or with extra axes of size 1). A
Zarr group that is an OME-Zarr image (``multiscales`` metadata) gives its first dataset, the
full resolution; any other group the only 3-D array beneath it, at any depth. Several 3-D
arrays, none, or a name the file lacks is an error that lists what the file holds.

OME-Zarr (NGFF v0.4 in .zattrs, v0.5 under "ome" in zarr.json; zarr gives both as the group's
attributes). The multiscale's ``axes`` name the array's dimensions: x, y and z become (nz, ny,
nx) in whatever order the file has them, and every other axis (t, c, ...) must have size 1 and
is dropped. Spacing and origin come from the ``coordinateTransformations``: the dataset's (a
scale, optionally then a translation), then the multiscale's, applied in that order as the
spec says, so that world = ms_scale * (ds_scale * index + ds_translation) + ms_translation. An
array that is one of an image's datasets is read the same way, with its own transformations:
named by ``dataset`` (e.g. "1", a coarser level), the only array beneath a plain group (an image
nested in one), or a store of its own in the image's folder (a path such as image.zarr/0). Units (an axis's ``unit``) are not converted:
the spacing is in the file's units. Where a plain Zarr array's format 3 ``dimension_names`` name
x, y and z, they order its dimensions as an image's axes do.

HDF5 datasets and plain Zarr arrays have no standard geometry. Their attributes ``spacing`` and
``origin`` in waveiso's (x, y, z) order (as in an .npz file) are read, and where ``spacing`` is
absent ``element_size_um``, the sample size in micrometres in (z, y, x) order (ilastik, Fiji's
HDF5 plugins). Without them: spacing 1, origin 0.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from waveiso.raw import check_memory

__all__ = ["hdf5_files", "read_hdf5", "read_zarr"]

_SPACE = ("x", "y", "z")
_LISTED = 12  # arrays named in an error message, at most
# samples, spacing (x, y, z), origin (x, y, z), and the array's path in the file as dataset= names
# it (None for a store that is one array)
_Volume = tuple[np.ndarray, Any, Any, str | None]
_UNIT = (1.0, 1.0, 1.0)
_ZERO = (0.0, 0.0, 0.0)


def read_zarr(zarr: Any, path: Path, dataset: str | None) -> _Volume:
    """The volume of the Zarr store ``path`` (a folder) named by ``dataset`` (see above)."""
    root = zarr.open(store=str(path), mode="r")
    if not isinstance(root, zarr.Group):
        if dataset is not None:
            raise ValueError(f"{path.name}: expected a Zarr group holding {dataset!r}, found a single array of "
                             f"shape {tuple(root.shape)} (read it without dataset= or --dataset)")
        return _level_of_parent_image(zarr, path, root)
    if dataset is None:
        return _zarr_group(zarr, path.name, root, root)
    try:
        node = root[dataset]
    except (KeyError, ValueError):  # ValueError: a path zarr does not take, such as "a/../b"
        raise ValueError(f"{path.name}: expected an array or group named {dataset!r}, found none "
                         f"({_listing(_volumes(_zarr_arrays(zarr, root)), '3-D arrays')})") from None
    if isinstance(node, zarr.Group):
        return _zarr_group(zarr, path.name, root, node)
    return _zarr_array(path.name, root, node, lambda: _zarr_arrays(zarr, root))


def read_hdf5(h5py: Any, path: Path, dataset: str | None) -> _Volume:
    """The volume of the HDF5 file ``path`` named by ``dataset`` (see above)."""
    with h5py.File(str(path), "r") as f:
        node = f if dataset is None else f.get(dataset)
        if node is None:
            link = f.get(dataset, getlink=True)
            found = "none" if link is None else f"{_link_text(link)}, whose target does not exist"
            raise ValueError(f"{path.name}: expected a dataset or group named {dataset!r}, found {found} "
                             f"({_listing(_volumes(_hdf5_datasets(h5py, f)), '3-D datasets')})")
        if isinstance(node, h5py.Group):
            node = _only_volume(path.name, _hdf5_datasets(h5py, node), "dataset", dataset)
        elif not isinstance(node, h5py.Dataset):
            raise ValueError(f"{path.name}: expected {dataset!r} to be a dataset or group, found a "
                             f"{type(node).__name__}")
        else:
            _check_named(path.name, "dataset", dataset, node.shape or (), lambda: _hdf5_datasets(h5py, f))
        _check_memory(path.name, node.name.lstrip("/"), node.shape, node.dtype)
        return (node[()], *_attribute_geometry(path.name, node.attrs, node.shape), node.name.lstrip("/"))


def hdf5_files(h5py: Any, path: Path) -> list[Path]:
    """The HDF5 file ``path`` and the files its data may be read from, each once, at any depth:
    the HDF5 files of its external links and virtual datasets' sources, and its datasets'
    external raw storage. HDF5 takes a relative name beside the file or in the working directory
    (by default and by its prefix variables): both are listed where they exist."""
    found = [path]
    pending = [path]
    while pending:
        current = pending.pop()
        hdf5: list[str] = []
        raw: list[str] = []

        def link(_: str, node: Any) -> None:
            if isinstance(node, h5py.ExternalLink):
                hdf5.append(node.filename)

        def dataset(_: str, node: Any) -> None:
            if isinstance(node, h5py.Dataset):
                raw.extend(name for name, *_ in node.external or [])
                if node.is_virtual:
                    hdf5.extend(source.file_name for source in node.virtual_sources())

        with h5py.File(str(current), "r") as f:
            f.visititems_links(link)
            f.visititems(dataset)
        for names, is_hdf5 in ((hdf5, True), (raw, False)):
            for name in names:
                name = Path(name.decode() if isinstance(name, bytes) else name)
                for candidate in (name,) if name.is_absolute() else (current.parent / name, name):
                    if candidate.is_file() and not any(candidate.samefile(seen) for seen in found):
                        found.append(candidate)
                        if is_hdf5:
                            pending.append(candidate)
    return found


def _link_text(link: Any) -> str:
    """An h5py SoftLink or ExternalLink in words."""
    target = getattr(link, "path", "?")
    where = getattr(link, "filename", None)
    return f"a link to {target!r}" + ("" if where is None else f" in file {where!r}")


def _attribute_geometry(name: str, attrs: Any, shape: tuple[int, ...]) -> tuple[Any, Any]:
    """Spacing and origin (x, y, z) from an array's attributes ``spacing`` and ``origin``, or
    ``element_size_um``; read_file checks their values."""
    if "spacing" in attrs:
        spacing = attrs["spacing"]
    elif "element_size_um" in attrs:
        spacing = _element_size(name, attrs["element_size_um"], shape)
    else:
        spacing = _UNIT
    return spacing, attrs["origin"] if "origin" in attrs else _ZERO


def _element_size(name: str, value: Any, shape: tuple[int, ...]) -> tuple[float, ...]:
    """element_size_um, one size per axis of the dataset in its (z, y, x) order, as (x, y, z):
    the sizes of extra axes of size 1 (a channel axis, say) dropped, as the axes are."""
    try:
        sizes = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        sizes = None
    if sizes is not None and len(sizes) == len(shape) and len(shape) > 3:
        sizes = sizes[[i for i, n in enumerate(shape) if n != 1]]
    if sizes is None or len(sizes) != 3:
        raise ValueError(f"{name}: expected element_size_um to give 3 sizes (z, y, x), or one per axis of the "
                         f"dataset's shape {tuple(shape)}, found {value!r}")
    return tuple(float(v) for v in sizes[::-1])


# ---- choosing the array ---------------------------------------------------------------------------

def _is_volume(shape: tuple[int, ...] | None) -> bool:
    """3-D, or 3-D once axes of size 1 are dropped (as formats reads such an array)."""
    shape = shape or ()
    return len(shape) == 3 or (len(shape) > 3 and sum(n != 1 for n in shape) == 3)


def _volumes(items: list[tuple[str, Any, Any, Any]]) -> list[tuple[str, Any, Any, Any]]:
    return [item for item in items if _is_volume(item[1])]


def _check_named(name: str, noun: str, dataset: str, shape: tuple[int, ...], items: Any) -> None:
    """Refuse the array ``dataset`` names unless it is 3-D; items() lists the file's arrays."""
    if not _is_volume(shape):
        raise ValueError(f"{name}: expected a 3-D {noun} (nz, ny, nx), found {dataset!r} of shape {tuple(shape)} "
                         f"({_listing(_volumes(items()), f'3-D {noun}s')})")


def _listing(items: list[tuple[str, Any, Any, Any]], what: str) -> str:
    if not items:
        return f"no {what}"
    named = [f"{name} {tuple(shape)} {np.dtype(dtype).name}" for name, shape, dtype, _ in items[:_LISTED]]
    more = f", and {len(items) - _LISTED} more" if len(items) > _LISTED else ""
    return f"{what}: {', '.join(named)}{more}"


def _only_volume(name: str, items: list[tuple[str, Any, Any, Any]], noun: str, group: str | None) -> Any:
    """The node of the one 3-D entry of ``items`` (path, shape, dtype, node), else the error."""
    volumes = _volumes(items)
    where = f" in group {group!r}" if group else ""
    if len(volumes) == 1:
        return volumes[0][3]
    if volumes:
        raise ValueError(f"{name}: expected one 3-D {noun}{where}, found {len(volumes)} "
                         f"({_listing(volumes, f'3-D {noun}s')}); choose one with dataset= or --dataset NAME")
    raise ValueError(f"{name}: expected a 3-D {noun} (nz, ny, nx){where}, found none ({_listing(items, f'{noun}s')})")


def _zarr_arrays(zarr: Any, group: Any) -> list[tuple[str, Any, Any, Any]]:
    arrays = [node for _, node in group.members(max_depth=None) if not isinstance(node, zarr.Group)]
    return sorted(((a.path, a.shape, a.dtype, a) for a in arrays), key=lambda item: item[0])


def _hdf5_datasets(h5py: Any, group: Any) -> list[tuple[str, Any, Any, Any]]:
    found: list[tuple[str, Any, Any, Any]] = []

    def visit(_: str, node: Any) -> None:
        if isinstance(node, h5py.Dataset):
            found.append((node.name.lstrip("/"), node.shape or (), node.dtype, node))

    group.visititems(visit)
    return found


def _zarr_group(zarr: Any, name: str, root: Any, group: Any) -> _Volume:
    """An OME-Zarr image's full resolution, else the group's only 3-D array."""
    multiscale = _multiscale(name, group)
    if multiscale is not None:
        return _ome_image(name, group, multiscale, multiscale["datasets"][0])
    arrays = _zarr_arrays(zarr, group)
    return _zarr_array(name, root, _only_volume(name, arrays, "array", group.path or None), lambda: arrays)


def _zarr_array(name: str, root: Any, array: Any, items: Any) -> _Volume:
    """An array of the store: one level of an OME-Zarr image (the multiscales of the group it is
    in list it) with that level's geometry, else a plain 3-D array (geometry from its attributes); items()
    lists the store's arrays for the error where it is not 3-D."""
    parent, _, base = array.path.rpartition("/")
    image = _ome_level(name, root[parent] if parent else root, base)
    if image is not None:
        return image
    _check_named(name, "array", array.path, array.shape, items)
    return _plain(name, array)


def _level_of_parent_image(zarr: Any, path: Path, array: Any) -> _Volume:
    """A store that is one array: a level of the OME-Zarr image in the folder above, if that
    image lists it (a path such as image.zarr/0), else a plain array."""
    try:
        parent = zarr.open_group(store=str(path.parent), mode="r")
    except Exception:  # no Zarr group above: an array store of its own
        parent = None
    image = None if parent is None else _ome_level(path.name, parent, path.name)
    data, spacing, origin, _ = image if image is not None else _plain(path.name, array)
    return data, spacing, origin, None  # the store is the array: there is no dataset= to name


# ---- OME-Zarr -------------------------------------------------------------------------------------

def _multiscale(name: str, group: Any) -> dict | None:
    """The group's first OME-Zarr multiscale (v0.5 keeps it under "ome"), or None."""
    attrs = dict(group.attrs)
    meta = attrs["ome"] if isinstance(attrs.get("ome"), dict) else attrs
    multiscales = meta.get("multiscales")
    if multiscales is None:
        return None
    first = multiscales[0] if isinstance(multiscales, list) and multiscales else None
    datasets = first.get("datasets") if isinstance(first, dict) else None
    if not isinstance(datasets, list) or not datasets or not all(
            isinstance(d, dict) and isinstance(d.get("path"), str) for d in datasets):
        raise ValueError(f"{name}: expected OME-Zarr multiscales listing their datasets by path, found "
                         f"{multiscales!r}")
    return first


def _ome_level(name: str, group: Any, path: str) -> _Volume | None:
    """The dataset ``path`` of the group's OME-Zarr image with its geometry, or None where the
    group is no image or its multiscales do not list that path."""
    multiscale = _multiscale(name, group)
    entry = None if multiscale is None else next((d for d in multiscale["datasets"] if d.get("path") == path), None)
    return None if entry is None else _ome_image(name, group, multiscale, entry)


def _ome_image(name: str, group: Any, multiscale: dict, entry: dict) -> _Volume:
    where = str(entry.get("path"))
    try:
        array = group[where]
    except KeyError:
        raise ValueError(f"{name}: expected the array {where!r} that the OME-Zarr multiscales list, found none in "
                         f"group {group.path or '/'!r}") from None
    full = f"{group.path}/{where}" if group.path else where
    shape = tuple(array.shape)
    # Before NGFF v0.3 there were no axes: the arrays were 5-D (t, c, z, y, x).
    axes = [str(a.get("name") if isinstance(a, dict) else a).lower()
            for a in multiscale.get("axes", "tczyx"[-len(shape):])]
    if len(axes) != len(shape):
        raise ValueError(f"{name}: expected {len(shape)} OME-Zarr axes for dataset {full!r} of shape {shape}, found "
                         f"{len(axes)} ({', '.join(axes)})")
    data = _arranged(name, full, array, axes, "OME-Zarr axes")
    transforms = [entry.get("coordinateTransformations", []), multiscale.get("coordinateTransformations", [])]
    for given in transforms:
        if not isinstance(given, list):
            raise ValueError(f"{name}: expected OME-Zarr coordinateTransformations as a list, found {given!r}")
    scale, shift = _transform(name, transforms[0] + transforms[1], len(shape))
    return data, tuple(scale[axes.index(a)] for a in _SPACE), tuple(shift[axes.index(a)] for a in _SPACE), full


def _arranged(name: str, full: str, array: Any, axes: list[str], what: str) -> np.ndarray:
    """The samples of ``array`` (at ``full`` in the store ``name``) as (nz, ny, nx), its
    dimensions named by ``axes``: x, y and z once each, every other one of size 1 (dropped)."""
    shape = tuple(array.shape)
    if sorted(a for a in axes if a in _SPACE) != sorted(_SPACE):
        raise ValueError(f"{name}: expected {what} x, y and z (once each), found {', '.join(axes)}")
    for axis, n in zip(axes, shape):
        if axis not in _SPACE and n != 1:
            index = [":" if a in _SPACE else "0" for a in axes]
            while index[-1] == ":":  # trailing full slices go without saying
                index.pop()
            where = f"{name}/{full}" if full else name
            raise ValueError(f"{name}: expected size 1 along axis {axis!r}, found {n} (axes {', '.join(axes)}, "
                             f"shape {shape}); waveiso reads one 3-D volume: pick one by slicing in numpy, e.g. "
                             f"waveiso.Volume(zarr.open_array({where!r}, mode='r')[{', '.join(index)}]) for "
                             f"{axis} = 0")
    _check_memory(name, full, [n for a, n in zip(axes, shape) if a in _SPACE], array.dtype)
    data = np.asarray(array[tuple(slice(None) if a in _SPACE else 0 for a in axes)])
    kept = [a for a in axes if a in _SPACE]
    return data.transpose([kept.index(a) for a in ("z", "y", "x")])


def _plain(name: str, array: Any) -> _Volume:
    """A Zarr array that is no level of an image: its dimensions in the order its format 3
    dimension_names give where they name x, y and z, else (nz, ny, nx); its geometry from its
    attributes."""
    names = getattr(array.metadata, "dimension_names", None)
    axes = [str(n).lower() for n in names] if names and None not in names else []
    geometry = _attribute_geometry(name, dict(array.attrs), tuple(array.shape))
    if set(_SPACE) <= set(axes):
        data = _arranged(name, array.path, array, axes, "dimension names")
    else:
        _check_memory(name, array.path, array.shape, array.dtype)
        data = np.asarray(array[...])
    return data, *geometry, array.path or None


def _check_memory(name: str, where: str, shape: Any, dtype: Any) -> None:
    """Refuse to read an array larger than the memory available: unwritten chunks take no room in
    a file, so a file of kilobytes may declare petabytes."""
    needed = math.prod(shape) * np.dtype(dtype).itemsize
    check_memory(name, needed, f"the array {where or '/'!r} of shape {tuple(shape)} {np.dtype(dtype).name} needs "
                               f"{needed} bytes")


def _transform(name: str, transforms: list, ndim: int) -> tuple[list[float], list[float]]:
    """The per-axis scale and translation of a sequence of OME-Zarr transformations, the first
    applied first."""
    scale, shift = [1.0] * ndim, [0.0] * ndim
    for transform in transforms:
        kind = transform.get("type") if isinstance(transform, dict) else None
        if kind == "identity":
            continue
        values = transform.get(kind) if kind in ("scale", "translation") else None
        try:
            values = [float(v) for v in values]  # type: ignore[union-attr]
        except (TypeError, ValueError):
            values = None
        if values is None or len(values) != ndim:
            raise ValueError(f"{name}: expected OME-Zarr coordinateTransformations of type scale or translation "
                             f"with {ndim} numbers (one per axis), found {transform!r}")
        if kind == "scale":
            scale = [s * v for s, v in zip(scale, values)]
            shift = [t * v for t, v in zip(shift, values)]
        else:
            shift = [t + v for t, v in zip(shift, values)]
    return scale, shift
