"""Head-on sweeps at the API edge: resolve the swept field, validate its values, and build one
batch of SI cases from the base case (the same conversion as a single case, on array leaves)."""

from __future__ import annotations

import types
import typing
from typing import Annotated

import numpy as np
from pydantic import BaseModel, TypeAdapter, ValidationError

from app.convert import headon_inputs
from app.schemas.headon import FloeSpec, HeadOnRequest, IceSpec, ShipSpec
from core.errors import FmaxInputError
from core.headon.system import PhysicalInputError

#: alternatives that a swept field replaces (exactly-one-of groups of docs/api.md)
EXCLUSIVE = [
    ("ice.equivalent_stiffness_mn_m", "ice.kappa", "ice.pressure_c1_mpa"),
    ("speed_kn", "speed_m_s"),
    ("ship.hull_stiffness_lambda", "ship.midship_inertia_m4", "ship.first_bending_frequency_hz"),
]
GEOSIM = "geosim_scale"


class SweepError(FmaxInputError):
    """A sweep request that cannot be expanded into cases; ``field`` names the sweep input."""


def _numeric_fields(model: type[BaseModel], prefix: str) -> dict[str, object]:
    out = {}
    for name, info in model.model_fields.items():
        ann = info.annotation
        args = typing.get_args(ann)
        base = [a for a in args if a is not type(None)] if args else [ann]
        if base == [float]:
            out[prefix + name] = info
    return out


SWEEPABLE = {
    **_numeric_fields(ShipSpec, "ship."), **_numeric_fields(IceSpec, "ice."), **_numeric_fields(FloeSpec, "ice.floe."),
    **_numeric_fields(HeadOnRequest, ""),
}


def resolve(name: str, field: str) -> str:
    """Dotted path of a sweep parameter: as given, or the unique path ending in ``.name``."""
    if name == GEOSIM or name in SWEEPABLE:
        return name
    hits = [p for p in SWEEPABLE if p.split(".")[-1] == name]
    if len(hits) == 1:
        return hits[0]
    if hits:
        raise SweepError(field, f"{name!r} is ambiguous: use one of {', '.join(sorted(hits))}")
    raise SweepError(field, f"{name!r} is not a sweepable numeric input; use a dotted path such as ice.kappa, or geosim_scale")


def _validate_values(path: str, values: list[float], field: str) -> np.ndarray:
    if path == GEOSIM:
        arr = np.asarray(values, dtype=float)
        if np.any(~(arr > 0)) or np.any(arr > 10):
            raise SweepError(field, "geosim_scale values must lie in (0, 10]")
        return arr
    info = SWEEPABLE[path]
    adapter = TypeAdapter(list[Annotated[float, *info.metadata]])
    try:
        return np.asarray(adapter.validate_python(values, strict=True), dtype=float)
    except ValidationError as exc:
        err = exc.errors()[0]
        raise SweepError(f"{field}.{err['loc'][0]}", f"{path}: {err['msg']}") from None  # loc: values.<index>


def _ns(obj):
    if isinstance(obj, dict):
        return types.SimpleNamespace(**{k: _ns(v) for k, v in obj.items()})
    return obj


def _set(dump: dict, path: str, value) -> None:
    node = dump
    keys = path.split(".")
    for k in keys[:-1]:
        if node.get(k) is None:
            raise SweepError("parameter", f"the case has no {'.'.join(keys[:-1])} to sweep {path} in")
        node = node[k]
    node[keys[-1]] = value


def sweep_inputs(req, settings_max_points: int):
    """-> (paths, axes values, SI HeadOnInputs with array leaves of shape (n,))."""
    paths = [resolve(req.parameter, "parameter")]
    axes = [_validate_values(paths[0], req.values, "values")]
    if req.parameter2 is not None:
        paths.append(resolve(req.parameter2, "parameter2"))
        axes.append(_validate_values(paths[1], req.values2, "values2"))
        if paths[1] == paths[0]:
            raise SweepError("parameter2", "parameter2 must differ from parameter")
    n = int(np.prod([a.size for a in axes]))
    if n > settings_max_points:
        raise SweepError("values", f"{n} sweep points exceed the limit of {settings_max_points}")
    grids = np.meshgrid(*axes, indexing="ij")
    dump = req.case.model_dump()
    for path, grid in zip(paths, grids):
        flat = grid.ravel()
        if path == GEOSIM:
            s = dump["ship"]
            for key, power in (("length_m", 1), ("displacement_t", 3), ("waterplane_area_m2", 2)):
                s[key] = s[key] * flat**power
            continue
        for group in EXCLUSIVE:
            if path in group:
                for other in group:
                    if other != path:
                        _set(dump, other, None)
        _set(dump, path, flat)
    floe = dump["ice"].get("floe")
    if floe is not None and np.any(np.asarray(floe["diameter_m"]) < 2.0 * np.asarray(floe["thickness_m"])):
        raise SweepError("values", "a floe diameter below twice its thickness is not a plate (eqs 31-37)")
    if dump["ice"]["pressure_c1_mpa"] is None and np.any(np.asarray(dump["ice"]["pressure_exponent_c2"]) != 0.5):
        raise SweepError("parameter", "pressure_exponent_c2 needs pressure_c1_mpa in the case")
    try:
        inputs = headon_inputs(_ns(dump))
    except PhysicalInputError:
        raise
    return paths, axes, inputs
