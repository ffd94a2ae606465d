"""What the viewer page lets the user change, read from the renderer at start-up.

The page builds its form from this list (GET /api/config), so what the renderer offers appears
without touching the page: a new backend in ``waveiso.backends()`` (e.g. "cuda") becomes an
option of the backend menu, a new root finder or composition an option of theirs, and a new
keyword of ``Renderer.render`` that this module knows (the wavelet level of detail ``lod``, the
ε of the paper's activation rule s/c > ε) becomes a slider as soon as ``render`` accepts it:
parameters are detected by introspecting its signature, never assumed. A control whose keyword
``render`` does not accept is left out, not shown disabled.

A control is a dict:
    name    the keyword of Renderer.render it sets
    label   what the page shows
    kind    "select" (with "options": [{"value", "label"}]) or "range" ("min", "max", "step"; with
            "optional": true the value may also be None, off, shown as a check box beside the
            slider, and "start" is where the slider stands while off)
    value   the initial value
    when    None, or {other control's name: [values]}: the control applies (is enabled) only
            while the other one has one of those values (e.g. the root finder only for the exact
            method)

With ``lod`` comes one control that is not a render keyword: ``colour`` ("shaded" or "levels"),
which the server applies to the finished frame (Frame.level_image(): the wavelet level of each
pixel, the paper's Figure 1 overlay). VIEW_CONTROLS names such controls.

The LOD control is offered only where the renderer has wavelet levels (renderer.levels > 0: not
with levels=0, nor for a volume of 12 or fewer samples per side), and it starts as render's own
default, None (off): plain full-resolution frames, without building the hierarchy. Switched on, its
slider spans [0, render_defaults()["lod_max"]] where the renderer states it, else [0, LOD_MAX]:
ε compares a node's diameter with its distance from the eye, so 0 refines everything and 0.01
keeps only nodes that look larger than a hundredth of their distance.
"""

from __future__ import annotations

import inspect
from typing import Any

from waveiso import COMPOSITIONS, DEGREES, ROOT_FINDERS
from waveiso.render import METHODS, Renderer, backends, render_defaults

__all__ = ["LOD_MAX", "VIEW_CONTROLS", "controls", "render_keywords"]

LOD_MAX = 0.0125
VIEW_CONTROLS = ("colour",)  # applied to the frame by the server, not passed to render
_LABELS = {
    "degree": {1: "1 tri-linear", 2: "2 tri-quadratic", 3: "3 tri-cubic"},
    "method": {"exact": "exact (first root)", "sampling": "sampling + bisection"},
    "rootfinder": {"lr81": "LR81", "mr07": "MR07", "rf": "regula falsi", "sturm": "Sturm"},
    "composition": {"naive": "naive", "pf": "PF", "sb0": "SB0", "sb1": "SB1", "sb2": "SB2"},
    "backend": {"cpu": "CPU", "cuda": "CUDA"},
    "colour": {"shaded": "shaded", "levels": "wavelet level"},
}


def render_keywords(renderer: Renderer) -> dict[str, Any]:
    """The keywords of renderer.render (beyond camera and iso) and their defaults (None where
    there is none)."""
    keywords = {}
    for name, parameter in inspect.signature(renderer.render).parameters.items():
        if name in ("camera", "iso") or parameter.kind in (parameter.VAR_POSITIONAL, parameter.VAR_KEYWORD):
            continue
        keywords[name] = None if parameter.default is parameter.empty else parameter.default
    return keywords


def _select(name: str, label: str, values: tuple, value: Any, when: dict | None = None) -> dict:
    labels = _LABELS.get(name, {})
    return {"name": name, "label": label, "kind": "select", "value": value, "when": when,
            "options": [{"value": v, "label": labels.get(v, str(v).upper() if isinstance(v, str) else str(v))}
                        for v in values]}


def controls(renderer: Renderer) -> list[dict]:
    """The controls of the renderer's render keywords, in the order the page shows them."""
    keywords = render_keywords(renderer)
    defaults = render_defaults()
    exact = {"method": ["exact"]}
    candidates = [
        _select("degree", "degree", tuple(DEGREES), renderer.degree),
        _select("method", "method", tuple(METHODS), keywords.get("method") or METHODS[0]),
        _select("rootfinder", "root finder", tuple(ROOT_FINDERS), keywords.get("rootfinder") or ROOT_FINDERS[0], exact),
        _select("composition", "composition", tuple(COMPOSITIONS), keywords.get("composition") or COMPOSITIONS[-1],
                exact),
        {"name": "sampling_step", "label": "sampling step (voxels)", "kind": "range", "min": 0.05, "max": 2.0,
         "step": 0.05, "value": defaults["sampling_step"], "when": {"method": ["sampling"]}},
        _select("backend", "backend", backends(), keywords.get("backend") or backends()[0]),
    ]
    if "lod" in keywords and renderer.levels > 0:  # without levels every lod frame is an error
        lod_max = float(defaults.get("lod_max", LOD_MAX))
        lod = keywords["lod"]
        start = float(defaults.get("lod", 0.0) if lod is None else lod)
        candidates.append({"name": "lod", "label": "LOD ε", "kind": "range", "min": 0.0, "max": lod_max,
                           "step": lod_max / 200.0, "value": None if lod is None else float(lod),
                           "optional": True, "start": start, "when": None})
        candidates.append(_select("colour", "colour", ("shaded", "levels"), "shaded"))
    return [c for c in candidates if c["name"] in keywords or c["name"] in VIEW_CONTROLS]
