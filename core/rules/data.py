"""UR I2 rule data: load and validate the coefficient tables (``core/data/iacs_ur_i2.toml`` schema).

The tables are a replaceable file: :func:`load_rule_data` takes a path (``None``: the bundled,
UNVERIFIED copy), checks every key the formulas need, and returns a :class:`RuleData` carrying the
file's path, its SHA-256 (of the exact bytes parsed) and its own ``[rule] verified`` flag, so a
report can say which tables it used. A missing or malformed key raises :class:`RuleDataError`
naming that key (``bow_area.fa1_const``); the file's units are the rule's published units.
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

__all__ = ["RuleData", "RuleDataError", "load_rule_data", "default_rule_data", "POLAR_CLASS_KEYS", "SCHEMA"]

POLAR_CLASS_KEYS: tuple[str, ...] = tuple(f"PC{i}" for i in range(1, 8))

#: text keys every documented block carries
_DOC_KEYS = ("revision", "source", "confidence", "clause")

#: block -> {key: kind}; kinds: 'num' (finite), 'pos' (finite > 0), 'int+' (integer >= 1), 'str', 'bool'
SCHEMA: dict[str, dict[str, str]] = {
    "rule": {"title": "str", "revision": "str", "source": "str", "confidence": "str", "verified": "bool"},
    "class_factors": {k: "str" for k in _DOC_KEYS},
    "bow_area": {
        **{k: "str" for k in _DOC_KEYS}, "patch_clause": "str",
        "fa1_const": "pos", "fa1_quad": "num", "fa1_x_ref": "num", "fa2_coef": "pos", "fa3": "pos",
        "d_exponent": "num", "d_min_kt": "num", "ar_coef": "pos", "ar_min": "num",
        "q_f_exp": "num", "q_ar_exp": "num", "p_f_exp": "num", "p_cfd_exp": "num", "p_ar_exp": "num",
    },
    "bow_region": {**{k: "str" for k in _DOC_KEYS}, "sub_regions": "int+", "aft_margin_l": "num"},
    "displacement_factor": {**{k: "str" for k in _DOC_KEYS}, "exponent": "num", "slope": "num"},
    "longitudinal": {
        **{k: "str" for k in _DOC_KEYS}, "moment_clause": "str",
        "f1_coef": "pos", "f1_ki_exp": "num", "f1_sin_exp": "num", "f1_dk_exp": "num", "f2_coef": "pos",
        "k_h_coef": "pos", "k_f_exp": "num", "delta_min_kt": "num", "wedge_alpha_max_deg": "pos",
        "m_coef": "pos", "m_sin_exp": "num",
    },
    "distribution": {"revision": "str", "source": "str", "confidence": "str"},
}
_CLASS_ROW = ("cf_c", "cf_f", "cf_d", "cf_dis", "cf_l")
_DISTRIBUTIONS = ("shear_positive", "shear_negative", "moment")


class RuleDataError(ValueError):
    """The rule data file is missing a key or has a malformed one; ``key`` is its dotted path."""

    def __init__(self, path: str, key: str, reason: str):
        super().__init__(f"rule data file {path}: key '{key}': {reason}")
        self.path, self.key, self.reason = path, key, reason


@dataclass(frozen=True)
class RuleData:
    """A validated UR I2 data file (numbers as floats, text as given)."""

    path: str  # where it was read ('<bundled> core/data/iacs_ur_i2.toml' for the packaged copy)
    sha256: str  # hex SHA-256 of the file's bytes
    bundled: bool  # True: the copy shipped with the package
    tables: dict[str, Any] = field(repr=False, compare=False)

    @property
    def verified(self) -> bool:
        """The file's own ``[rule] verified`` flag (the reviewer's statement, not checked here)."""
        return bool(self.tables["rule"]["verified"])

    @property
    def revision(self) -> str:
        return self.tables["rule"]["revision"]

    @property
    def source(self) -> str:
        return self.tables["rule"]["source"]

    @property
    def title(self) -> str:
        return self.tables["rule"]["title"]

    def block(self, name: str) -> dict[str, Any]:
        return self.tables[name]

    def num(self, block: str, key: str) -> float:
        return float(self.tables[block][key])

    def clause(self, block: str, key: str = "clause") -> str:
        return str(self.tables[block][key])

    def info(self) -> dict[str, Any]:
        """What a report quotes about the tables used."""
        return {"path": self.path, "sha256": self.sha256, "verified": self.verified, "bundled": self.bundled,
                "title": self.title, "revision": self.revision, "source": self.source,
                "confidence": self.tables["rule"]["confidence"]}


def _check(path: str, key: str, value: Any, kind: str) -> Any:
    if kind == "str":
        if not isinstance(value, str) or not value.strip():
            raise RuleDataError(path, key, f"must be a non-empty string, got {value!r}")
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise RuleDataError(path, key, f"must be true or false, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RuleDataError(path, key, f"must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise RuleDataError(path, key, f"must be finite, got {value!r}")
    if kind == "pos" and v <= 0.0:
        raise RuleDataError(path, key, f"must be > 0, got {value!r}")
    if kind == "int+" and (v != int(v) or v < 1):
        raise RuleDataError(path, key, f"must be an integer >= 1, got {value!r}")
    return int(v) if kind == "int+" else v


def _table(path: str, parent: dict, name: str, where: str) -> dict:
    t = parent.get(name)
    if t is None:
        raise RuleDataError(path, where, "missing table")
    if not isinstance(t, dict):
        raise RuleDataError(path, where, f"must be a table, got {type(t).__name__}")
    return t


def validate_tables(raw: dict[str, Any], path: str = "<rule data>") -> dict[str, Any]:
    """The validated tables of a parsed data file (a new dict), else :class:`RuleDataError` naming the key."""
    out: dict[str, Any] = {}
    for block, keys in SCHEMA.items():
        t = _table(path, raw, block, block)
        clean = dict(t)
        for key, kind in keys.items():
            if key not in t:
                raise RuleDataError(path, f"{block}.{key}", "missing")
            clean[key] = _check(path, f"{block}.{key}", t[key], kind)
        out[block] = clean
    cf = out["class_factors"]
    for pc in POLAR_CLASS_KEYS:
        row = _table(path, cf, pc, f"class_factors.{pc}")
        clean_row = {}
        for k in _CLASS_ROW:
            if k not in row:
                raise RuleDataError(path, f"class_factors.{pc}.{k}", "missing")
            clean_row[k] = _check(path, f"class_factors.{pc}.{k}", row[k], "pos")
        cf[pc] = clean_row
    extra = [k for k, v in cf.items() if isinstance(v, dict) and k not in POLAR_CLASS_KEYS]
    if extra:
        raise RuleDataError(path, f"class_factors.{extra[0]}", f"unknown Polar Class (expected {', '.join(POLAR_CLASS_KEYS)})")
    dist = out["distribution"]
    for name in _DISTRIBUTIONS:
        where = f"distribution.{name}"
        d = _table(path, dist, name, where)
        pts = {}
        for k in ("x_over_l", "factor"):
            if k not in d:
                raise RuleDataError(path, f"{where}.{k}", "missing")
            if not isinstance(d[k], list) or len(d[k]) < 2:
                raise RuleDataError(path, f"{where}.{k}", f"must be a list of at least 2 numbers, got {d[k]!r}")
            pts[k] = [_check(path, f"{where}.{k}[{i}]", v, "num") for i, v in enumerate(d[k])]
        x = pts["x_over_l"]
        if len(x) != len(pts["factor"]):
            raise RuleDataError(path, f"{where}.factor", f"must have as many points as x_over_l ({len(x)}), got {len(pts['factor'])}")
        if x[0] != 0.0 or x[-1] != 1.0 or any(b <= a for a, b in zip(x, x[1:])):
            raise RuleDataError(path, f"{where}.x_over_l", "must increase strictly from 0 to 1")
        dist[name] = {**d, **pts}
    return out


def _bundled_bytes() -> bytes:
    return resources.files("core").joinpath("data", "iacs_ur_i2.toml").read_bytes()


def _from_bytes(data: bytes, path: str, bundled: bool) -> RuleData:
    try:
        raw = tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise RuleDataError(path, "<file>", f"not UTF-8 text ({exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise RuleDataError(path, "<file>", f"not valid TOML ({exc})") from None
    return RuleData(path=path, sha256=hashlib.sha256(data).hexdigest(), bundled=bundled,
                    tables=validate_tables(raw, path))


def load_rule_data(path: str | Path | None = None) -> RuleData:
    """Read and validate a UR I2 data file; ``None``: the bundled copy. Raises :class:`RuleDataError`."""
    if path is None:
        return _from_bytes(_bundled_bytes(), "<bundled> core/data/iacs_ur_i2.toml", True)
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise RuleDataError(str(p), "<file>", f"cannot be read ({exc.strerror or exc})") from None
    return _from_bytes(data, str(p.resolve()), False)


@lru_cache(maxsize=1)
def default_rule_data() -> RuleData:
    """The bundled tables, loaded once."""
    return load_rule_data(None)
