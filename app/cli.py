"""``fmax`` command line: the same schemas and ``app.services`` calls as the REST API, for tool pipelines.

    fmax headon case.json [-o out.json] [--format json|csv]
    fmax sweep sweep.json [--format csv]
    fmax report case.json -o report.html
    fmax shoulder case.json [--estimate]        (3D run locally, progress bar on stderr)
    fmax floe-size study.json
    fmax polar-class rules.json
    fmax serve [--host H] [--port P] [--workers N]   (the service itself: app.serve)
    fmax synthesize case.json --range ice.kappa=0.1:1 --range speed_kn=2:10 [--samples 1e6] [--terms ...]

Input is JSON or TOML (by extension, ``-`` reads JSON from stdin); output JSON (default) or CSV.
Bad input exits with status 2 and names each field and reason; a case the model cannot solve, 3.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
import tomllib
from pathlib import Path

from pydantic import ValidationError

EXIT_INPUT = 2
EXIT_PHYSICS = 3


def load_input(path: str) -> dict:
    if path == "-":
        return json.load(sys.stdin)
    p = Path(path)
    text = p.read_bytes()
    if p.suffix.lower() == ".toml":
        return tomllib.loads(text.decode())
    return json.loads(text)


def as_json(model, out: dict) -> dict:
    """Serialise a result exactly as the REST response model does."""
    return model.model_validate(out).model_dump(mode="json")


def _rows_csv(columns: dict[str, list]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    names = list(columns)
    w.writerow(names)
    for row in zip(*columns.values()):
        w.writerow(row)
    return buf.getvalue()


def _headon(data, args):
    from app.schemas.headon import HeadOnRequest
    from app.services.headon import headon_json

    out = headon_json(HeadOnRequest.model_validate(data))
    if args.format == "csv":
        th = out["time_history"]
        cols = {k: v for k, v in th.items() if isinstance(v, list)}
        return _rows_csv(cols)
    return out


def _sweep(data, args):
    from app.schemas.sweep import HeadOnSweepRequest, HeadOnSweepResult
    from app.services.headon import sweep

    out = as_json(HeadOnSweepResult, sweep(HeadOnSweepRequest.model_validate(data)))
    if args.format == "csv":
        cols = {out["parameter"]: _expand(out, 0)}
        if out["parameter2"]:
            cols[out["parameter2"]] = _expand(out, 1)
        for k in ("fmax_normal_mn", "fmax_vertical_mn", "time_of_max_s", "contact_duration_s", "kappa",
                  "rule_fmax_normal_mn", "c2_factor", "c2_corrected_fmax_normal_mn"):
            cols[k] = out[k]
        return _rows_csv(cols)
    return out


def _expand(out, axis):
    import numpy as np

    grids = np.meshgrid(*[np.asarray(out["values"])] + ([np.asarray(out["values2"])] if out["values2"] else []), indexing="ij")
    return grids[axis].ravel().tolist()


def _report(data, args):
    from app.schemas.headon import HeadOnRequest
    from app.web.report import render_report

    return render_report(HeadOnRequest.model_validate(data))


def _shoulder(data, args):
    from app.convert import shoulder_case, shoulder_result
    from app.schemas.shoulder import ShoulderRequest
    from app.services.shoulder import estimate_dict
    from core.shoulder import simulate, simulate_adaptive

    req = ShoulderRequest.model_validate(data)
    case = shoulder_case(req)
    est = {k: v for k, v in estimate_dict(case).items() if k in ("fmax_mn", "time_of_max_s")}
    if args.estimate:
        return est

    def bar(frac):
        n = int(40 * frac)
        sys.stderr.write(f"\r[{'#' * n}{'.' * (40 - n)}] {100 * frac:5.1f} %")
        sys.stderr.flush()

    sim = req.simulation
    if sim.method == "adaptive":
        res = simulate_adaptive(case, duration_s=sim.duration_s, sample_dt_s=sim.dt_s, progress=bar, max_points=sim.max_points)
    else:
        res = simulate(case, dt_s=sim.dt_s, duration_s=sim.duration_s, progress=bar, max_points=sim.max_points)
    bar(1.0)
    sys.stderr.write("\n")
    out = shoulder_result(res)
    out["estimate"] = est
    if args.format == "csv":
        return _rows_csv({"time_s": out["time_history"]["time_s"], "force_mn": out["time_history"]["force_mn"],
                          **{k: v for k, v in out["ship_motion"].items()}})
    return out


def _floe_size(data, args):
    from app.schemas.studies import FloeSizeRequest, FloeSizeResult
    from app.services.studies import floe_size

    out = as_json(FloeSizeResult, floe_size(FloeSizeRequest.model_validate(data)))
    if args.format == "csv":
        return _rows_csv({"diameter_m": out["diameter_m"], "fmax_normal_mn": out["fmax_normal_mn"],
                          "cumulative_probability": out["cumulative_probability"]})
    return out


def _polar_class(data, args):
    from app.schemas.rules import PolarClassRequest, PolarClassResult
    from app.services.rules import polar_class

    return as_json(PolarClassResult, polar_class(PolarClassRequest.model_validate(data)))


class OptionError(ValueError):
    """A malformed command-line option (exit status 2)."""


def _parse_range(text: str) -> tuple[str, dict]:
    """'path=min:max' or 'path=min:max:log' -> (path, RangeSpec JSON)."""
    path, sep, spec = text.partition("=")
    parts = spec.split(":")
    if not sep or len(parts) not in (2, 3) or (len(parts) == 3 and parts[2] != "log"):
        raise OptionError(f"--range {text!r}: use path=min:max or path=min:max:log")
    try:
        lo, hi = float(parts[0]), float(parts[1])
    except ValueError:
        raise OptionError(f"--range {text!r}: min and max must be numbers") from None
    return path.strip(), {"min": lo, "max": hi, "log": len(parts) == 3}


def _synthesize(data, args):
    from app.schemas.synthesis import RuleSynthesisRequest, RuleSynthesisResult
    from app.services.synthesis import synthesize

    body = dict(data) if isinstance(data, dict) and "case" in data else {"case": data}
    ranges = dict(body.get("ranges") or {})
    for text in args.range or ():
        path, spec = _parse_range(text)
        ranges[path] = spec
    body["ranges"] = ranges
    if args.samples is not None:
        try:
            samples = float(args.samples)
        except ValueError:
            raise OptionError(f"--samples {args.samples!r}: a number (e.g. 1e6)") from None
        if not samples.is_integer():
            raise OptionError(f"--samples {args.samples}: a whole number (e.g. 1e6)")
        body["samples"] = int(samples)
    for key in ("terms", "target", "sampling", "seed"):
        if getattr(args, key, None) is not None:
            body[key] = getattr(args, key)
    return as_json(RuleSynthesisResult, synthesize(RuleSynthesisRequest.model_validate(body)))


COMMANDS = {
    "headon": (_headon, "analytical head-on ram (POST /api/v1/headon)"),
    "sweep": (_sweep, "analytical sweep (POST /api/v1/headon/sweep)"),
    "report": (_report, "HTML report of a head-on case"),
    "shoulder": (_shoulder, "3D shoulder impact, run locally"),
    "floe-size": (_floe_size, "design force over a floe-size distribution"),
    "polar-class": (_polar_class, "IACS UR I2 rule loads"),
    "synthesize": (_synthesize, "fit a design rule over ranges of a case (POST /api/v1/rules/synthesis, any size)"),
}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="fmax", description="Ship-ice ramming loads (TP 12734E)")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (_, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text)
        p.add_argument("input", help="case file (.json or .toml), or - for JSON on stdin")
        p.add_argument("-o", "--output", help="write here instead of stdout")
        p.add_argument("--format", choices=("json", "csv"), default="json")
        if name == "shoulder":
            p.add_argument("--estimate", action="store_true", help="only the 1D energy estimate")
        if name == "synthesize":
            p.add_argument("--range", action="append", metavar="PATH=MIN:MAX[:log]", help="a sampled input (repeatable)")
            p.add_argument("--samples", help="samples of the exact model, e.g. 1e6 (up to 1e7)")
            p.add_argument("--terms", nargs="+", help="terms of the rule (default: eq 61's four)")
            p.add_argument("--target", choices=("fmax_normal_mn", "fmax_vertical_mn", "moment_peak_mnm"))
            p.add_argument("--sampling", choices=("sobol", "lhs", "random"))
            p.add_argument("--seed", type=int)
    from app import serve

    serve.add_arguments(sub.add_parser("serve", help="start the service (uvicorn, TCP_NODELAY with any number of workers)"))
    args = parser.parse_args(argv)
    if args.command == "serve":
        return serve.run_from_args(args)
    from app.errors import HANDLED

    try:
        data = load_input(args.input)
        out = COMMANDS[args.command][0](data, args)
    except (OSError, json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        print(f"fmax: cannot read {args.input}: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except OptionError as exc:
        print(f"fmax: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except ValidationError as exc:
        for err in exc.errors():
            loc = ".".join(str(p) for p in err["loc"]) or "(input)"
            print(f"fmax: {loc}: {err['msg']}", file=sys.stderr)
        return EXIT_INPUT
    except HANDLED as exc:
        print(f"fmax: {getattr(exc, 'field', 'input')}: {getattr(exc, 'reason', None) or exc}", file=sys.stderr)
        return EXIT_PHYSICS
    except ArithmeticError as exc:
        print(f"fmax: the case could not be solved: {exc}", file=sys.stderr)
        return EXIT_PHYSICS
    text = out if isinstance(out, str) else json.dumps(out, indent=2)
    if args.output:
        Path(args.output).write_text(text)
    else:
        sys.stdout.write(text if text.endswith("\n") else text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
