"""Context of the HTML report: the same numbers as ``POST /api/v1/headon`` plus plots and methods.

``render_report(req)`` is the page: ``app.services.report.headon_report`` for the numbers, then
``report_context(req, result)``, which takes the validated request and the dict of ``app.convert.headon_result``
(so the report shows exactly what the JSON API returns) and builds everything ``templates/report.html``
needs. Later sections hook in without touching this module's callers:

* ``extra_columns``: list of ``{"title", "values": {row_key: number}, "note"}``, shown beside the
  direct values of the results table (e.g. IACS Polar Class rule values; row keys in ``RESULT_ROWS``);
* ``extra_sections``: list of ``{"id", "title", "html"}`` (already-safe HTML, e.g. from ``plots``),
  or override the template blocks ``numerical_vs_analytical`` / ``c2_study`` in a child template.
"""

from __future__ import annotations

import base64
import csv
import io
import json
from urllib.parse import quote, urlencode

from app.convert import canonical_json
from app.schemas.headon import HeadOnRequest
from app.web.forms import CHOICE_FIELDS, CHOICE_UNITS, GROUPS, form_values, share_query
from app.web.plots import Panel, Series, panels_svg
from app.web.sections import rule_sign
from core.constants import G, RHO_W

#: (key, label, symbol, unit, getter) of the results table; ``key`` is what extra columns refer to
RESULT_ROWS = (
    ("fmax_normal_mn", "Maximum normal bow force", "F_n,max", "MN", lambda r: r["fmax_normal_mn"]),
    ("fmax_vertical_mn", "Vertical bow force at F_n,max", "F_z = G_μ1 F_n", "MN", lambda r: r["fmax_vertical_mn"]),
    ("rule_fmax_normal_mn", "Eq 61 one-line formula", "F_n,max (eq 61)", "MN", lambda r: r["rule_formula"]["fmax_normal_mn"]),
    ("rule_deviation_percent", "Eq 61 deviation from the exact value", "(eq 61 − exact)/exact", "%",
     lambda r: r["rule_formula"]["deviation_percent"]),
    ("c2_factor", "Pressure-area correction factor", "r(C2) (eq 70)", "–", lambda r: r["c2_correction"]["factor"]),
    ("c2_fmax_normal_mn", "C2-corrected normal force", "r(C2) F_n,max", "MN", lambda r: r["c2_correction"]["fmax_normal_mn"]),
    ("kappa", "Non-dimensional ice stiffness", "κ (eq 52)", "–", lambda r: r["kappa"]),
    ("equivalent_stiffness_mn_m", "Equivalent ice stiffness", "keq", "MN/m", lambda r: r["equivalent_stiffness_mn_m"]),
    ("hull_stiffness_lambda", "Non-dimensional hull stiffness", "λ (eq 29)", "–", lambda r: r["hull_stiffness_lambda"]),
    ("principal_frequency_rad_s", "Principal frequency", "Ω (eq 53)", "rad/s", lambda r: r["principal_frequency_rad_s"]),
    ("time_of_max_s", "Time of maximum", "t_max", "s", lambda r: r["time_of_max_s"]),
    ("contact_duration_s", "Contact duration", "t_c", "s", lambda r: r["contact_duration_s"]),
    ("peak_moment_mnm", "Peak bending moment", "max |M|", "MNm", lambda r: r["hull_girder"]["peak_moment_mnm"]),
    ("peak_moment_x_over_l", "Station of the peak moment", "x'/L", "–", lambda r: r["hull_girder"]["peak_moment_x_over_l"]),
    ("peak_shear_mn", "Peak shear force", "max |Q|", "MN", lambda r: r["hull_girder"]["peak_shear_mn"]),
    ("end_moment_residual_mnm", "Stern-end moment residual", "max |M(0)|", "MNm", lambda r: r["hull_girder"]["end_moment_residual_mnm"]),
    ("end_shear_residual_mn", "Stern-end shear residual", "max |Q(0)|", "MN", lambda r: r["hull_girder"]["end_shear_residual_mn"]),
)


def fmt(v, digits: int = 4) -> str:
    """Engineering display of a number (the exact value is kept in ``data-value``)."""
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    v = float(v)
    if v == 0:
        return "0"
    a = abs(v)
    if 1e-3 <= a < 1e6:
        s = f"{v:.{digits}g}"
        return s if "e" not in s else f"{v:.{max(0, digits - len(str(int(a))))}f}"
    return f"{v:.{digits - 1}e}"


def _data_url(text: str, mime: str) -> str:
    return f"data:{mime};base64,{base64.b64encode(text.encode()).decode()}"


def histories_csv(result: dict) -> str:
    th = result["time_history"]
    cols = [k for k, v in th.items() if isinstance(v, list)]
    modal = th.get("modal_coordinates") or {}
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    stations = result["hull_girder"].get("station_histories") or []
    header = cols + [f"{k}_coordinate" for k in modal]
    for s in stations:
        header += [f"shear_mn_at_{s['x_over_l']:g}", f"moment_mnm_at_{s['x_over_l']:g}"]
    w.writerow(header)
    for i in range(len(th["time_s"])):
        row = [th[c][i] for c in cols] + [modal[k][i] for k in modal]
        for s in stations:
            row += [s["shear_mn"][i], s["moment_mnm"][i]]
        w.writerow([repr(float(x)) for x in row])
    return buf.getvalue()


def envelopes_csv(result: dict) -> str:
    g = result["hull_girder"]
    cols = ["x_over_l", "shear_max_mn", "shear_min_mn", "moment_max_mnm", "moment_min_mnm"]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for row in zip(*(g[c] for c in cols)):
        w.writerow([repr(float(x)) for x in row])
    return buf.getvalue()


_CHOICE_LABEL = {"hull_stiffness": "Hull stiffness", "ice_stiffness": "Ice stiffness", "speed_unit": "Ram speed"}


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def input_rows(req: HeadOnRequest, result: dict) -> list[dict]:
    """The inputs as the user sees them, grouped as in the form (defaults filled in)."""
    values = form_values(req)
    groups = []
    for g in GROUPS:
        rows = []
        for f in g.fields:
            v = values.get(f.name, "")
            label, symbol, unit = f.label, f.symbol, f.unit
            if f.name in ("hull_stiffness_value", "ice_stiffness_value", "speed"):
                continue  # shown on the row of its choice
            if f.name.startswith("ice.floe.") and values.get("floe") != "floe":
                continue
            if f.name.startswith("ship.mass_distribution.") and values.get("ship.mass_distribution") != "tabulated":
                continue
            if f.name == "ship.youngs_modulus_gpa" and values.get("hull_stiffness") != "inertia":
                continue
            if f.name in ("ice.pressure_exponent_c2", "ice.elastic_stiffness_mn_m") and values.get("ice_stiffness") != "c1":
                continue
            if f.name in CHOICE_UNITS:
                value_field = CHOICE_FIELDS[f.name][0]
                symbol, unit = CHOICE_UNITS[f.name].get(v, ("", ""))
                label = _CHOICE_LABEL[f.name]
                v = values.get(value_field, "") if v != "rigid" else "rigid hull"
            elif f.kind in ("radio", "select"):
                v = dict(f.choices).get(v, v)
            if f.kind == "list" and len(v) > 200:
                v = v[:200] + " …"
            if f.name == "ship.bending_modes" and not v:
                v = f"{result['bending_modes']} (default)"
            rows.append({"label": label, "symbol": symbol, "unit": unit, "value": v or "(default)", "name": f.name,
                         "numeric": _is_number(v)})
        groups.append({"title": g.title, "rows": rows})
    return groups


def _methods(req: HeadOnRequest, result: dict) -> dict:
    ship, ice = req.ship, req.ice
    g = result["hull_girder"]
    n_modes = result["bending_modes"]
    eqs = [
        "Bow-ice contact of a wedge bow on a square ice edge: contact area and normal force, eqs 7-11; force "
        "components with friction, eq 13 (G_μ1 = cos β − μ sin β, G_μ2 = sin β + μ cos β).",
        "Ship surge, eq 12; heave and pitch, eq 16, with I_th = M(1+dz)(R_th L)²/12 and A2 = (1/3)(R_A2 L/2)² Awp (eq 55).",
    ]
    if ice.pressure_c1_mpa is not None:
        eqs.append("Ice given by the pressure-area law p = C1 A^-C2 (eq 64), linearised at C2 = 0.5 (eq 11) and in "
                   "series with the elastic ice stiffness k_ice (eqs 5, 38) to give keq.")
    if n_modes:
        eqs.append(f"{n_modes} free-free uniform-beam bending mode(s), eqs 22-29, ω_n² = λ Ω² (β_nL/β_1L)⁴; bow "
                   "deflection in the kinematic condition, eq 30.")
    else:
        eqs.append("Rigid hull: no bending modes.")
    if ice.floe is not None:
        eqs.append("Finite round floe (rigid disc): surge and edge heave, eqs 31-37.")
    else:
        eqs.append("Infinite ice (no floe motion).")
    eqs += [
        "Closed-form residue solution of the linear system, eqs 36-42 and 56-60: all roots σ_j = −ω_j² real and "
        "negative, found by bracketed root finding; F_n(t) = Σ b_j sin(ω_j t) until the first zero of F_n.",
        "Hull girder vertical shear force and bending moment from inertia, hydrostatic restoring and the bow "
        "force, eqs 43-49; envelopes are max/min over the contact on a grid of at least 64 points per shortest period.",
        "One-line rule formula, eq 61, shown beside the exact value with its deviation (never used to tune the exact model).",
    ]
    if ice.pressure_c1_mpa is not None:
        eqs.append("Energy method, eqs 64-69, and the C2 correction factor r(C2) of eq 70 applied to the analytical Fmax.")
    assumptions = [
        "Linear, two-way contact (the analytical model): the solution is valid while F_n > 0.",
        "Ship CG amidships, contact point at x_c = L/2; all initial displacements zero, surge speed v at t = 0.",
        f"Constants: ρ_w = {RHO_W:g} kg/m³, g = {G:g} m/s², 1 kn = 1852/3600 m/s.",
    ]
    if ice.pressure_exponent_c2 != 0.5:
        assumptions.append("C2 ≠ 0.5: the time histories and envelopes are those of the linear (C2 = 0.5) law; only the "
                           "corrected force applies eq 70.")
    kind = g["mass_distribution"]
    gy = g["distribution_gyradii"]
    if kind == "uniform":
        dist = ("Uniform sectional mass M(1+dz)/L and breadth Awp/L: the report's eqs 43-48 as printed. With R_th or "
                "R_A2 different from 1 this is not consistent with the pitch inertia and waterplane inertia, so the "
                "shear and moment do not vanish at the free stern end (residual stated below).")
    elif kind == "consistent":
        dist = ("Consistent distributions (docs/theory.md §3): m(u) = m0 (1 + c P2(u)), c = 5(R_th² − 1)/2, and the same form "
                "for the breadth with R_A2, u = 2ξ/L; they keep the totals and the centroid and match the second "
                "moments, so Q and M vanish at both ends by the heave and pitch equations.")
    else:
        dist = ("Tabulated sectional mass and breadth (user table), linearly interpolated and scaled to the "
                "displacement and waterplane area.")
    if kind != "uniform" and n_modes:
        dist += (" The uniform-beam bending mode shapes were mass-orthogonalised (Gram-Schmidt in the mass-weighted "
                 "inner product) against rigid heave, rigid pitch and the lower modes and renormalised to unit modal "
                 "mass; their frequencies stay those of eq 29 (a Ritz-type choice).")
    dist += (f" Implied gyradii: mass {gy['mass_gyradius']:.4f}, breadth {gy['breadth_gyradius']:.4f} (× L/√12); "
             f"centroids x'/L {gy['mass_centroid_x_over_l']:.4f}, {gy['breadth_centroid_x_over_l']:.4f}.")
    inconsistencies = []
    if ice.friction > 0:
        inconsistencies.append("Friction trend (Fig 16): eq 13 as printed gives about −10 % force per +0.1 in μ, the "
                               "report's text says +10 %; eq 13 is followed.")
    if ice.floe is not None:
        sign = "+ as printed (eq 35)" if ice.floe.edge_term_sign == "printed" else "− as derived (eq 32)"
        inconsistencies.append(f"Eq 32 vs eqs 34/35, sign of the 4(H/D) G_μ2 term of G_i: {sign} used here "
                               "(effect on Fmax under 1 %).")
    if ship.hull_stiffness_lambda is not None or ship.midship_inertia_m4 is not None or ship.first_bending_frequency_hz is not None:
        how = ("λ as given" if ship.hull_stiffness_lambda is not None else
               "λ derived from E I (eq 29)" if ship.midship_inertia_m4 is not None else
               "λ derived from f1 = √λ Ω / 2π")
        inconsistencies.append(f"Table 1 f1 = 0.93 Hz vs Table 2 λ = 25 (0.81 Hz): {how}.")
    if n_modes:
        inconsistencies.append("The text's w1(L/2) = 2/√M is taken as 2/√(M(1+dz)) (required by eq 51).")
        inconsistencies.append("Eq 43 prints the bending acceleration without (1+dz); it is included (consistent with eq 47).")
    if kind == "uniform":
        inconsistencies.append("Girder peak locations: with the printed equations the moment envelope peaks near x'/L = 0.70 "
                               "and the shear's local maximum is near 0.35 (report: 0.65 and 0.40); not tuned to the report.")
    else:
        inconsistencies.append("Girder peak locations: the report's (x'/L 0.65 for the moment, 0.40 for the shear) belong to "
                               "its uniform distribution; with the printed equations that distribution peaks near 0.70 and "
                               f"0.35. This {kind} distribution peaks at x'/L = {g['peak_moment_x_over_l']:.3f}.")
    inconsistencies.append("Eq 61 is claimed to be within ±4 % for 20-40 deg, κ 0.1-1.0; an independent evaluation found "
                           "−3 % to +18 % over that range. It is shown for comparison only.")
    return {"equations": eqs, "assumptions": assumptions, "distribution": dist, "inconsistencies": inconsistencies}


def _rule_series(result: dict, rules: dict | None) -> tuple[tuple, tuple, str]:
    """UR I2 design shear and moment distributions on the axes of the direct envelopes."""
    if not rules or "longitudinal" not in rules:
        return (), (), ""
    lon, s = rules["longitudinal"], rule_sign(result)
    xr = lon["x_over_l"]
    pc = rules["polar_class"]
    shear = (Series(xr, [s * v for v in lon["shear_positive_mn"]], f"UR I2 {pc} F_I (C_f+)", "-.", color="C2"),
             Series(xr, [s * v for v in lon["shear_negative_mn"]], f"UR I2 {pc} F_I (C_f-)", ":", color="C2"))
    moment = (Series(xr, [s * v for v in lon["moment_mnm"]], f"UR I2 {pc} M_I", "-.", color="C2"),)
    note = (f" Green dash-dot: UR I2 {pc} design shear F_I = C_f F_IB and moment M_I (I2.13.3-4), drawn with "
            f"sign {'−' if s < 0 else '+'} so that the rule moment lies on the governing side of the direct envelope.")
    return shear, moment, note


def _plots(result: dict, rules: dict | None = None) -> list[dict]:
    th, g = result["time_history"], result["hull_girder"]
    t = th["time_s"]
    tmax = result["time_of_max_s"]
    figs = [
        {"id": "fig-forces", "caption": "Bow force histories over the contact: normal F_n and vertical F_z = G_μ1 F_n.",
         "svg": panels_svg([Panel((Series(t, th["normal_force_mn"], "normal F_n", color="C0"),
                                   Series(t, th["vertical_force_mn"], "vertical F_z", "--", color="C3")),
                                  "time [s]", "force [MN]", "Bow force", vlines=(tmax,))])},
        {"id": "fig-motions", "caption": "Ship heave at the CG, bow heave u_z (eq 30) and pitch, positive up"
                                         + ("; floe edge heave (eqs 33-37, drawn positive up)" if th.get("floe_edge_heave_m") else "")
                                         + ".",
         "svg": panels_svg([
             Panel((Series(t, th["heave_m"], "heave z (CG)", color="C0"),
                    Series(t, th["bow_heave_m"], "bow heave u_z", "--", color="C2"),
                    *((Series(t, [-v for v in th["floe_edge_heave_m"]], "floe edge (up)", ":", color="C4"),)
                      if th.get("floe_edge_heave_m") else ())), "time [s]", "heave [m]", "Heave"),
             Panel((Series(t, th["pitch_deg"], "pitch θ (bow up)", color="C1"),), "time [s]", "pitch [deg]", "Pitch"),
         ], columns=2, panel_height_in=2.5)},
    ]
    x = g["x_over_l"]
    res = (f"end residual at the stern: max |Q(0)| = {fmt(g['end_shear_residual_mn'])} MN, "
           f"max |M(0)| = {fmt(g['end_moment_residual_mnm'])} MNm")
    rule_shear, rule_moment, rule_note = _rule_series(result, rules)
    figs.append({"id": "fig-girder",
                 "caption": f"Hull girder envelopes over the contact ({g['mass_distribution']} distribution), "
                            f"x'/L from the stern (0) to the bow (1); {res}.{rule_note} {SIGN_CONVENTION}",
                 "svg": panels_svg([
                     Panel((Series(x, g["shear_max_mn"], "max", color="C0"), Series(x, g["shear_min_mn"], "min", "--", color="C0"),
                            *rule_shear),
                           "x'/L", "shear Q [MN]", "Shear force envelope"),
                     Panel((Series(x, g["moment_max_mnm"], "max", color="C3"), Series(x, g["moment_min_mnm"], "min", "--", color="C3"),
                            *rule_moment),
                           "x'/L", "moment M [MNm] (+ hog, − sag)", "Bending moment envelope", vlines=(g["peak_moment_x_over_l"],)),
                 ], columns=2, panel_height_in=2.6)})
    stations = g.get("station_histories") or []
    if stations:
        figs.append({"id": "fig-stations", "caption": "Shear force and bending moment histories at the requested stations. " + SIGN_CONVENTION,
                     "svg": panels_svg([
                         Panel(tuple(Series(t, s["shear_mn"], f"x'/L = {s['x_over_l']:g}") for s in stations),
                               "time [s]", "shear Q [MN]", "Shear at stations"),
                         Panel(tuple(Series(t, s["moment_mnm"], f"x'/L = {s['x_over_l']:g}") for s in stations),
                               "time [s]", "moment M [MNm] (+ hog, − sag)", "Moment at stations"),
                     ], columns=2, panel_height_in=2.5)})
    return figs


def numerical_plots(result: dict, num: dict) -> list[dict]:
    """Fig 31-like history comparison and the Figs 38-39-like C2 study."""
    figs = []
    runs = num.get("runs") or {}
    if runs:
        th = result["time_history"]
        series = [Series(th["time_s"], th["normal_force_mn"], "analytical (linear, two-way)", color="0.25")]
        style = {"irreversible": ("-", "C0"), "two-way": ("--", "C3")}
        for mode, r in runs.items():
            series.append(Series(r["time_history"]["time_s"], r["time_history"]["normal_force_mn"],
                                 f"numerical, {mode}", style[mode][0], color=style[mode][1]))
        figs.append({"id": "fig-numerical",
                     "caption": "Normal bow force: numerical 2D ram (irreversible and two-way crushing) and the "
                                "analytical solution, same axes (cf. report Fig 31).",
                     "svg": panels_svg([Panel(tuple(series), "time [s]", "normal force F_n [MN]",
                                              "Numerical vs analytical")])})
    st = num.get("study")
    if st:
        c2 = st["c2"]
        figs.append({"id": "fig-c2-study",
                     "caption": f"Fmax against the pressure-area exponent C2 at the case's speed, {num['c1_note']} "
                                "(cf. report Figs 38-39): numerical irreversible and two-way crushing and the eq 70 "
                                "corrected analytical force.",
                     "svg": panels_svg([
                         Panel((Series(c2, st["irreversible_mn"], "numerical, irreversible", "o-", color="C0"),
                                Series(c2, st["two_way_mn"], "numerical, two-way", "s--", color="C3"),
                                Series(c2, st["eq70_mn"], "analytical x r(C2), eq 70", "^:", color="C2")),
                               "C2", "Fmax [MN]", "Fmax vs C2"),
                         Panel((Series(c2, st["ratio_irreversible"], "irreversible", "o-", color="C0"),
                                Series(c2, st["ratio_two_way"], "two-way", "s--", color="C3"),
                                Series(c2, st["ratio_eq70"], "eq 70", "^:", color="C2")),
                               "C2", "Fmax(C2) / Fmax(0.5)", "Ratio to C2 = 0.5", hlines=(1.0,)),
                     ], columns=2, panel_height_in=2.8)})
    return figs


def report_context(req: HeadOnRequest, result: dict, *, extra_columns=None, extra_sections=None,
                   options=None, rules: dict | None = None, numerical: dict | None = None) -> dict:
    values = form_values(req)
    query = share_query(values)
    if options is not None and options.query_items():
        query += "&" + urlencode(options.query_items())
    result_json = json.dumps(result, indent=1)
    input_json = json.dumps(req.model_dump(mode="json"), indent=1, sort_keys=True)
    rows = []
    for key, label, symbol, unit, get in RESULT_ROWS:
        v = get(result)
        rows.append({"key": key, "label": label, "symbol": symbol, "unit": unit, "value": v, "text": fmt(v)})
    return {
        "req": req,
        "result": result,
        "fmt": fmt,
        "inputs": input_rows(req, result),
        "rows": rows,
        "modes": result["modes"],
        "rule": result["rule_formula"],
        "warnings": result["warnings"],
        "provenance": result["provenance"],
        "canonical_input": canonical_json(req),
        "methods": _methods(req, result),
        "plots": _plots(result, rules),
        "rules": rules,
        "numerical": numerical,
        "numerical_plots": numerical_plots(result, numerical) if numerical else [],
        "options": options,
        "studies_path": "/studies?" + share_query(values),
        "share_path": "/report?" + query,
        "form_path": "/?" + query,
        "downloads": [
            {"name": "input JSON", "file": "fmax-input.json", "href": _data_url(input_json, "application/json")},
            {"name": "result JSON", "file": "fmax-result.json", "href": _data_url(result_json, "application/json")},
            {"name": "histories CSV", "file": "fmax-histories.csv", "href": _data_url(histories_csv(result), "text/csv")},
            {"name": "envelopes CSV", "file": "fmax-envelopes.csv", "href": _data_url(envelopes_csv(result), "text/csv")},
        ],
        "extra_columns": list(extra_columns or []),
        "extra_sections": list(extra_sections or []),
        "quote": quote,
    }




#: the method documents the report cites, served read-only at /docs/methods/<name> (app/web/methods -> docs/)
METHOD_DOCS = (("theory.md", "Theory notes (docs/theory.md)"), ("api.md", "API reference (docs/api.md)"),
               ("equations.md", "Equation index (docs/equations.md)"))

#: the hull girder sign convention, stated beside every moment and shear plot and table
SIGN_CONVENTION = ("Sign convention: M > 0 hogging (deck in tension), M < 0 sagging (deck in compression); "
                   "Q > 0 when the resultant of the loads forward of the station acts downward. The upward bow "
                   "ice force sags the girder, so the governing side of the moment envelope is its minimum.")


def case_options(options: dict):
    """The report's PageOptions of a case's ``options`` (CaseOptions as stored)."""
    from app.web.sections import PageOptions

    return PageOptions(polar_class=options.get("polar_class", "none"),
                       numerical=options.get("numerical", "none") != "none" or bool(options.get("c2_study")))


def case_downloads(case: dict) -> list[dict]:
    stem = f"{case['id']}-r{case['revision']}"
    q = f"?revision={case['revision']}"
    return [{"name": "case file (input JSON)", "file": f"{stem}-input.json", "href": f"/cases/{case['id']}/input.json{q}"},
            {"name": "results CSV", "file": f"{stem}-result.csv", "href": f"/cases/{case['id']}/result.csv{q}"},
            {"name": "report PDF", "file": f"{stem}-report.pdf", "href": f"/cases/{case['id']}/report.pdf{q}"}]


def results_csv(result: dict) -> str:
    """The results table (key, quantity, value, unit) followed by the girder envelopes."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["key", "quantity", "value", "unit"])
    for key, label, _symbol, unit, get in RESULT_ROWS:
        v = get(result)
        w.writerow([key, label, "" if v is None else repr(float(v)), unit])
    w.writerow([])
    return buf.getvalue() + envelopes_csv(result)


def report_data(req: HeadOnRequest, options=None):
    from app.services.report import headon_report
    from app.web.sections import PageOptions

    options = options or PageOptions()
    return headon_report(req, options.polar_class, options.numerical)


def render_report(req: HeadOnRequest, base_url: str = "", options=None, *, case: dict | None = None,
                  history: list[dict] | None = None, build: dict | None = None, data=None, pdf: bool = False) -> str:
    """The HTML report of a case (solve errors propagate: PhysicalInputError, ArithmeticError).
    With ``case`` (a saved revision) it carries the title block, revision history and build identity."""
    from app.web.sections import PageOptions, rule_column
    from app.web.templating import render_text

    options = options or PageOptions()
    data = data or report_data(req, options)
    rules = data.rules
    columns = [rule_column(rules)] if rules and "longitudinal" in rules else []
    ctx = report_context(req, data.result, options=options, rules=rules, numerical=data.numerical,
                         extra_columns=columns)
    ctx["share_url"] = base_url.rstrip("/") + ctx["share_path"]
    ctx.update(case=case, history=history or [], build=build, pdf=pdf, method_docs=METHOD_DOCS,
               sign_convention=SIGN_CONVENTION)
    if case is not None:
        ctx["downloads"] = case_downloads(case)
        ctx["form_path"] = f"/cases/{case['id']}/edit"
    return render_text("report.html", **ctx)


__all__ = ["METHOD_DOCS", "RESULT_ROWS", "SIGN_CONVENTION", "case_downloads", "case_options", "results_csv", "envelopes_csv", "fmt", "histories_csv", "render_report", "report_context"]
