"""The HTML form <-> ``HeadOnRequest`` (docs/api.md, docs/theory.md §1-5).

The form is only another way to fill ``HeadOnRequest``: every input has a flat field name (the JSON
path with dots, e.g. ``ship.length_m``) except the exactly-one-of choices, which are a radio button
plus one value box (``hull_stiffness`` + ``hull_stiffness_value``, ``ice_stiffness`` +
``ice_stiffness_value``, ``speed_unit`` + ``speed``, ``floe``). The same names are the query
parameters of the shareable ``GET /report?...`` link.

``parse_form`` turns the submitted strings into the JSON payload; ``validate_form`` runs pydantic on
it and maps every error location back to the form field it belongs to, so the template can show
the message next to that field. ``form_values`` goes the other way (a request -> form strings), used
to fill the form with the M.V. ARCTIC example and to build the shareable link of a report.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from urllib.parse import urlencode

from pydantic import ValidationError

from app.schemas.headon import ARCTIC_EXAMPLE, ARCTIC_FLOE_EXAMPLE, HeadOnRequest

FORM_ERROR = "_form"  #: key of errors that belong to no single field

EXAMPLES = {"arctic": ARCTIC_EXAMPLE, "arctic_floe": ARCTIC_FLOE_EXAMPLE}


@dataclass(frozen=True)
class FieldDef:
    name: str
    label: str
    symbol: str = ""
    unit: str = ""
    help: str = ""
    kind: str = "number"  # number | int | select | radio | list
    choices: tuple[tuple[str, str], ...] = ()
    default: str = ""
    required: bool = False

    @property
    def dom_id(self) -> str:
        return "f-" + self.name.replace(".", "-")


@dataclass(frozen=True)
class Group:
    key: str
    title: str
    fields: tuple[FieldDef, ...]
    help: str = ""


#: radio value -> schema path of the exactly-one-of fields
HULL_CHOICES = {
    "lambda": "ship.hull_stiffness_lambda",
    "inertia": "ship.midship_inertia_m4",
    "frequency": "ship.first_bending_frequency_hz",
    "rigid": None,
}
ICE_CHOICES = {"keq": "ice.equivalent_stiffness_mn_m", "kappa": "ice.kappa", "c1": "ice.pressure_c1_mpa"}
SPEED_CHOICES = {"kn": "speed_kn", "m_s": "speed_m_s"}
CHOICE_FIELDS = {  # radio name -> (value field, mapping)
    "hull_stiffness": ("hull_stiffness_value", HULL_CHOICES),
    "ice_stiffness": ("ice_stiffness_value", ICE_CHOICES),
    "speed_unit": ("speed", SPEED_CHOICES),
}
TABLE_FIELDS = ("x_over_l", "mass_t_per_m", "breadth_m")
#: radio name -> choice -> (symbol, unit) of the value box it selects
CHOICE_UNITS = {
    "hull_stiffness": {"lambda": ("λ", "–"), "inertia": ("I", "m⁴"), "frequency": ("f1", "Hz"), "rigid": ("", "ignored")},
    "ice_stiffness": {"keq": ("keq", "MN/m"), "kappa": ("κ", "–"), "c1": ("C1", "MPa")},
    "speed_unit": {"kn": ("v", "kn"), "m_s": ("v", "m/s")},
}
#: value box -> the radio that chooses what it means
VALUE_UNITS = {value_field: radio for radio, (value_field, _) in CHOICE_FIELDS.items()}

GROUPS: tuple[Group, ...] = (
    Group("ship", "Ship", (
        FieldDef("ship.length_m", "Length between perpendiculars", "L", "m", required=True),
        FieldDef("ship.displacement_t", "Displacement", "M", "t", required=True),
        FieldDef("ship.waterplane_area_m2", "Waterplane area", "Awp", "m²", required=True),
        FieldDef("ship.stem_angle_deg", "Stem angle to the horizontal", "β", "deg", required=True,
                 help="beta of eqs 7-13; eq 61 is stated for 20-40 deg"),
        FieldDef("ship.waterline_angle_deg", "Half waterline entrance angle", "α", "deg", required=True,
                 help="alpha of eqs 7-11"),
        FieldDef("ship.added_mass_surge", "Surge added-mass coefficient", "dx", "–", default="0.05",
                 help="eq 12: M(1+dx); report Table 2: 0.05"),
        FieldDef("ship.added_mass_heave", "Heave added-mass coefficient", "dz", "–", default="0.85",
                 help="eq 16: M(1+dz); report Table 2: 0.85"),
        FieldDef("ship.pitch_gyradius", "Pitch radius of gyration", "R_th", "× L/√12", default="0.83",
                 help="I_th = M(1+dz)(R_th L)²/12; Table 2: 0.83"),
        FieldDef("ship.waterplane_gyradius", "Waterplane radius of gyration", "R_A2", "× L/√12", default="0.95",
                 help="A2 = (1/3)(R_A2 L/2)² Awp (eq 55); Table 2: 0.95"),
    ), help="Particulars of report Tables 1-2; optional coefficients default to Table 2 (M.V. ARCTIC)."),
    Group("hull", "Hull girder", (
        FieldDef("hull_stiffness", "Hull stiffness given by", kind="radio", default="rigid", choices=(
            ("lambda", "λ, non-dimensional (eq 29)"), ("inertia", "midship I [m⁴] with E"),
            ("frequency", "2-node frequency f1 [Hz]"), ("rigid", "rigid hull (no bending)"))),
        FieldDef("hull_stiffness_value", "Hull stiffness value", "λ | I | f1", "– | m⁴ | Hz",
                 help="lambda = (β1L)⁴ EI / ((1+dz) ρw g Awp L³); f1 = √λ Ω / 2π (docs/theory.md §9: Table 1 "
                      "f1 0.93 Hz vs Table 2 λ 25)"),
        FieldDef("ship.youngs_modulus_gpa", "Young's modulus (with I only)", "E", "GPa", default="207"),
        FieldDef("ship.bending_modes", "Number of bending modes", "N", "0..5", kind="int",
                 help="free-free uniform-beam modes (eqs 22-29); blank: 1 with a stiffness, 0 when rigid"),
        FieldDef("ship.mass_distribution", "Mass and breadth distribution", kind="select", default="consistent",
                 choices=(("consistent", "consistent (default)"),
                          ("uniform", "uniform (eqs 43-48)"),
                          ("tabulated", "tabulated (below)")),
                 help="consistent: honours R_th and R_A2; uniform: the report's eqs 43-48 as printed, which leave "
                      "a non-zero moment at the stern when R_th, R_A2 ≠ 1 (docs/theory.md §3)"),
        FieldDef("ship.mass_distribution.x_over_l", "Table: stations from the stern", "x'/L", "–", kind="list",
                 help="numbers separated by spaces or commas, 0 (stern) to 1 (bow)"),
        FieldDef("ship.mass_distribution.mass_t_per_m", "Table: sectional mass", "m", "t/m", kind="list"),
        FieldDef("ship.mass_distribution.breadth_m", "Table: waterline breadth", "B", "m", kind="list"),
    ), help="Shear force and bending moment envelopes (eqs 43-49)."),
    Group("ice", "Ice", (
        FieldDef("ice_stiffness", "Ice stiffness given by", kind="radio", default="keq", choices=(
            ("keq", "keq [MN/m]"), ("kappa", "κ, non-dimensional (eq 52)"), ("c1", "C1 [MPa] of p = C1 A^-C2"))),
        FieldDef("ice_stiffness_value", "Ice stiffness value", "keq | κ | C1", "MN/m | – | MPa", required=True,
                 help="kappa = keq / (ρw g Awp) (eq 52); with C1: 1/keq = 1/(C1 G1) + 1/k_ice (eqs 11, 38)"),
        FieldDef("ice.pressure_exponent_c2", "Pressure-area exponent (with C1 only)", "C2", "–", default="0.5",
                 help="C2 ≠ 0.5 gives the eq 70 correction of the linear (C2 = 0.5) solution"),
        FieldDef("ice.elastic_stiffness_mn_m", "Elastic ice stiffness in series (with C1)", "k_ice", "MN/m",
                 default="20000"),
        FieldDef("ice.friction", "Ice-hull friction coefficient", "μ", "–", default="0.1",
                 help="eq 13: G_μ1 = cos β − μ sin β, G_μ2 = sin β + μ cos β"),
    )),
    Group("floe", "Floe", (
        FieldDef("floe", "Ice extent", kind="radio", default="infinite", choices=(
            ("infinite", "infinite ice"), ("floe", "round floe (eqs 31-37)"))),
        FieldDef("ice.floe.diameter_m", "Floe diameter", "D", "m"),
        FieldDef("ice.floe.thickness_m", "Floe thickness", "H", "m"),
        FieldDef("ice.floe.density_kg_m3", "Ice density", "ρ_i", "kg/m³", default="900"),
        FieldDef("ice.floe.added_mass_surge", "Floe surge added mass (blank: ship's dx)", "dx_i", "–"),
        FieldDef("ice.floe.added_mass_heave", "Floe heave added mass (blank: ship's dz)", "dz_i", "–"),
        FieldDef("ice.floe.edge_term_sign", "Sign of the 4(H/D) G_μ2 term of G_i", kind="select",
                 default="printed", choices=(("printed", "+ as printed in eq 35"), ("derived", "− as derived in eq 32")),
                 help="docs/theory.md §9; the effect on Fmax is under 1 %"),
    ), help="Only used with a round floe."),
    Group("scenario", "Scenario", (
        FieldDef("speed_unit", "Speed unit", kind="radio", default="kn", choices=(("kn", "knots"), ("m_s", "m/s"))),
        FieldDef("speed", "Ram speed", "v", "kn | m/s", required=True, help="Fmax is linear in v (eq 39)"),
    )),
    Group("output", "Output", (
        FieldDef("output.history_points", "Points of the time histories", unit="–", kind="int", default="201"),
        FieldDef("output.girder_stations", "Stations of the girder envelopes", unit="–", kind="int", default="51"),
        FieldDef("output.station_histories_x_over_l", "Stations for shear/moment histories", "x'/L", "–",
                 kind="list", help="up to 10 stations, e.g. 0.25 0.5 0.7"),
    )),
)

FIELDS: dict[str, FieldDef] = {f.name: f for g in GROUPS for f in g.fields}
DEFAULTS: dict[str, str] = {f.name: f.default for f in FIELDS.values()}


@dataclass
class FormState:
    values: dict[str, str]
    errors: dict[str, list[str]] = field(default_factory=dict)

    def add(self, name: str, message: str) -> None:
        msgs = self.errors.setdefault(name, [])
        if message not in msgs:
            msgs.append(message)


def default_state() -> FormState:
    return FormState(dict(DEFAULTS))


# ---------------------------------------------------------------- form strings -> JSON payload

def _number(text: str):
    t = text.strip()
    if re.fullmatch(r"[+-]?\d+,\d+", t):  # a decimal comma (3,5) is read as 3.5
        t = t.replace(",", ".")
    try:
        v = float(t)
    except ValueError:
        return text  # pydantic (strict) rejects the string with its own message
    return v if math.isfinite(v) else text


def _integer(text: str):
    try:
        return int(text)
    except ValueError:
        v = _number(text)
        return int(v) if isinstance(v, float) and v.is_integer() else text


def _list(text: str) -> list:
    return [_number(t) for t in re.split(r"[\s,;]+", text.strip()) if t]


def set_path(payload: dict, path: str, value) -> None:
    """``payload[a][b][c] = value`` for the dotted form-field name ``a.b.c`` (every form of the service)."""
    keys = path.split(".")
    node = payload
    for k in keys[:-1]:
        node = node.setdefault(k, {})
    node[keys[-1]] = value


def parse_form(raw: Mapping[str, str]) -> tuple[dict, FormState]:
    """Submitted strings -> (JSON payload for ``HeadOnRequest``, state with the entries kept)."""
    values = {name: str(raw.get(name, DEFAULTS[name]) or "").strip() for name in FIELDS}
    state = FormState(values)
    unknown = sorted(k for k in raw if k not in FIELDS and k != "example")
    if unknown:
        state.add(FORM_ERROR, "unknown parameter(s): " + ", ".join(unknown[:10]))
    payload: dict = {"ship": {}, "ice": {}, "output": {}}
    for name, radio_map in ((n, m) for n, (_, m) in CHOICE_FIELDS.items()):
        choice = values[name] or DEFAULTS[name]
        if choice not in radio_map:
            state.add(name, f"choose one of {', '.join(radio_map)}")
            continue
        value_field = CHOICE_FIELDS[name][0]
        target = radio_map[choice]
        text = values[value_field]
        if target is None:  # rigid hull: the value box is ignored
            continue
        if not text:
            state.add(value_field, "Field required")
            continue
        set_path(payload, target, _number(text))
    floe_choice = values["floe"] or "infinite"
    if floe_choice not in ("infinite", "floe"):
        state.add("floe", "choose infinite or floe")
    md = values["ship.mass_distribution"]
    for name, f in FIELDS.items():
        if f.kind == "radio" or name in ("hull_stiffness_value", "ice_stiffness_value", "speed"):
            continue
        if name.startswith("ice.floe.") and floe_choice != "floe":
            continue
        if name.startswith("ship.mass_distribution."):
            continue
        if name == "ship.youngs_modulus_gpa" and values["hull_stiffness"] != "inertia":
            continue
        text = values[name]
        if not text:
            continue
        if f.kind == "list":
            value = _list(text)
        elif f.kind == "int":
            value = _integer(text)
        elif f.kind == "select":
            value = text
        else:
            value = _number(text)
        if name == "ship.mass_distribution" and text == "tabulated":
            value = {k: _list(values[f"ship.mass_distribution.{k}"]) for k in TABLE_FIELDS}
        set_path(payload, name, value)
    if floe_choice == "floe":
        payload["ice"].setdefault("floe", {})
    if md != "tabulated":
        for k in TABLE_FIELDS:
            if values[f"ship.mass_distribution.{k}"]:
                state.add(f"ship.mass_distribution.{k}", "only used with the tabulated distribution")
    return payload, state


# ---------------------------------------------------------------- pydantic errors -> form fields

_DIRECT = {tuple(n.split(".")): n for n, f in FIELDS.items() if "." in n and f.kind != "radio"}
_DIRECT.update({tuple(t.split(".")): CHOICE_FIELDS[r][0] for r, (_, m) in CHOICE_FIELDS.items() for t in m.values() if t})


def field_for_loc(loc: tuple, message: str = "", state: FormState | None = None) -> str:
    """The form field that a pydantic / PhysicalInputError location belongs to."""
    loc = tuple(str(p) for p in loc if p != "body")
    if loc[:2] == ("ship", "mass_distribution"):
        rest = [p for p in loc[2:] if p in TABLE_FIELDS]
        return f"ship.mass_distribution.{rest[0]}" if rest else "ship.mass_distribution"
    if loc == ("ship",):
        return "ship.bending_modes" if "bending_modes" in message else "hull_stiffness"
    if loc == ("ice",):
        return "ice.pressure_exponent_c2" if "pressure_exponent_c2" in message else "ice_stiffness_value"
    if loc == ("ice", "floe"):
        return "floe"
    if loc == ():
        return "speed"
    for n in range(len(loc), 0, -1):
        if loc[:n] in _DIRECT:
            return _DIRECT[loc[:n]]
    return FORM_ERROR


def _message(err: dict) -> str:
    msg = str(err.get("msg", "invalid value")).removeprefix("Value error, ")
    loc = err.get("loc", ())
    if loc and isinstance(loc[-1], int):
        msg = f"item {loc[-1] + 1}: {msg}"
    if err.get("type") in ("float_type", "int_type", "float_parsing", "int_parsing", "int_from_float") and "input" in err:
        shown = repr(err["input"])
        msg += f" (got {shown[:40]}{'…' if len(shown) > 40 else ''})"
    return msg


def add_validation_errors(state: FormState, exc: ValidationError) -> None:
    tabulated = state.values.get("ship.mass_distribution") == "tabulated"
    for err in exc.errors():
        loc = tuple(err.get("loc", ()))
        if tabulated and len(loc) >= 3 and loc[:2] == ("ship", "mass_distribution") and str(loc[2]).startswith("literal"):
            continue  # the other branch of the union: not what the user chose
        state.add(field_for_loc(loc, str(err.get("msg", "")), state), _message(err))


def validate_form(raw: Mapping[str, str]) -> tuple[HeadOnRequest | None, FormState]:
    payload, state = parse_form(raw)
    req = None
    try:
        req = HeadOnRequest.model_validate(payload)
    except ValidationError as exc:
        add_validation_errors(state, exc)
    if state.errors:
        return None, state
    return req, state


# ---------------------------------------------------------------- request -> form strings

def _fmt(v) -> str:
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return str(int(v)) if v.is_integer() and abs(v) < 1e15 else repr(v)
    if isinstance(v, (list, tuple)):
        return " ".join(_fmt(x) for x in v)
    return str(v)


def form_values(req: HeadOnRequest | Mapping) -> dict[str, str]:
    """A request (model or JSON dict) -> the form's strings (inverse of ``parse_form``)."""
    if not isinstance(req, HeadOnRequest):
        req = HeadOnRequest.model_validate(req)
    d = req.model_dump(mode="json")
    values = dict(DEFAULTS)
    ship, ice = d["ship"], d["ice"]

    def get(path):
        node = d
        for k in path.split("."):
            node = node.get(k) if isinstance(node, dict) else None
        return node

    for name, f in FIELDS.items():
        if "." in name and f.kind != "radio" and not name.startswith("ship.mass_distribution"):
            v = get(name)
            values[name] = DEFAULTS[name] if v is None else _fmt(v)
    for radio, (value_field, mapping) in CHOICE_FIELDS.items():
        for choice, target in mapping.items():
            if target and get(target) is not None:
                values[radio], values[value_field] = choice, _fmt(get(target))
                break
        else:
            values[radio], values[value_field] = ("rigid", "") if radio == "hull_stiffness" else (values[radio], "")
    md = ship["mass_distribution"]
    if isinstance(md, dict):
        values["ship.mass_distribution"] = "tabulated"
        for k in TABLE_FIELDS:
            values[f"ship.mass_distribution.{k}"] = _fmt(md[k])
    else:
        values["ship.mass_distribution"] = md
    values["floe"] = "floe" if ice.get("floe") else "infinite"
    if values["hull_stiffness"] != "inertia":
        values["ship.youngs_modulus_gpa"] = DEFAULTS["ship.youngs_modulus_gpa"]
    if req.ship.bending_modes is None:
        values["ship.bending_modes"] = ""
    return values


def share_query(values: Mapping[str, str]) -> str:
    """Query string of the shareable ``GET /report?...`` link: only what differs from the defaults."""
    items = []
    for name in FIELDS:
        v = values.get(name, "")
        if v != DEFAULTS[name] and not (name.startswith("ice.floe.") and values.get("floe") != "floe"):
            items.append((name, v))
        elif name in CHOICE_FIELDS or name == "floe":
            items.append((name, v))  # keep the choices explicit: the link reads unambiguously
    return urlencode(items)
