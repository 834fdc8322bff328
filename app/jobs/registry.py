"""The pluggable registry of job kinds: ``register_kind(name, request_model, run_fn, check=None)``."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel

Progress = Callable[[float], None]
ShouldCancel = Callable[[], bool]
RunFn = Callable[[Any, Progress, ShouldCancel], dict]
SplitFn = Callable[[Any, int], list[tuple[Any, float]]]  # (request, cases per chunk) -> [(chunk request, weight)]
MergeFn = Callable[[Any, list[dict]], dict]  # (request, chunk results in order) -> the job's result


@dataclass(frozen=True)
class JobKind:
    name: str
    request_model: type[BaseModel]
    run_fn: RunFn
    check: Callable[[Any], None] | None = None  # extra physical validation at submission (raises *InputError(field))
    description: str = ""
    split: SplitFn | None = None  # big work as chunks (each a request of the same model) over the workers
    merge: MergeFn | None = None  # run on the service: the chunk results -> the result of the whole request
    result_model: type[BaseModel] | None = None  # the result's schema (OpenAPI: GET /api/v1/jobs/{id} types result by kind)


KINDS: dict[str, JobKind] = {}


def register_kind(name: str, request_model: type[BaseModel], run_fn: RunFn, check: Callable[[Any], None] | None = None,
                  description: str = "", split: SplitFn | None = None, merge: MergeFn | None = None,
                  result_model: type[BaseModel] | None = None) -> JobKind:
    """Register (or replace) a job kind. ``check(request)`` may raise an error with a ``field``
    attribute (ShoulderInputError, PhysicalInputError): the submission then gets a 422 naming
    ``input.<field>``, so a bad case never reaches a worker.

    ``split(request, n)`` (optional) cuts a big request into chunk requests of the same model (at most
    ``n`` cases each, with a progress weight); the chunks run as separate tasks (``run_fn`` on each)
    and ``merge(request, results)`` (run by the service) assembles the job's result. A kind without
    ``split`` runs as one chunk. The chunk plan depends only on the request and FMAX_JOB_CHUNK_CASES,
    so the local pool and a Dask cluster compute exactly the same chunks.

    ``result_model`` (optional) is the schema of the result: the OpenAPI document types the ``result``
    of ``GET /api/v1/jobs/{id}`` with it (a kind without one documents its result as an object).
    The kinds are loaded from ``app.jobs.kinds`` and every module ``app.jobs.*kinds`` (for example
    ``app/jobs/synthesis_kinds.py``), so a new kind joins the typed job union of the document."""
    k = JobKind(name, request_model, run_fn, check, description or (request_model.__doc__ or "").strip().split("\n")[0],
                split, merge, result_model)
    KINDS[name] = k
    return k


_LOADED = False


def _load() -> None:
    """Import the modules that register kinds: app.jobs.kinds and any app.jobs.<name>kinds."""
    global _LOADED
    if _LOADED:
        return
    _LOADED = True
    import importlib
    import pkgutil

    import app.jobs as pkg
    from app.jobs import kinds  # noqa: F401  (the built-in and added kinds register on import)

    for m in pkgutil.iter_modules(pkg.__path__):
        if m.name.endswith("kinds") and m.name != "kinds":
            importlib.import_module(f"app.jobs.{m.name}")


def get_kind(name: str) -> JobKind | None:
    _load()
    return KINDS.get(name)


def kind_names() -> list[str]:
    _load()
    return sorted(KINDS)


# ------------------------------------------------------------------ the typed job models (OpenAPI)

def _camel(name: str) -> str:
    return "".join(p.capitalize() for p in name.split("_"))


_MODELS: dict[tuple, dict] = {}


def job_models() -> dict:
    """Pydantic models built from the registry (cached per set of kinds):

    - ``kind``: the ``JobKindName`` enum (a Literal of every kind),
    - ``create``: the ``POST /api/v1/jobs`` body, a union discriminated by ``kind`` of
      ``<Kind>JobCreate {kind, input: <request model>}``,
    - ``job``: the ``GET /api/v1/jobs/{id}`` answer, a union discriminated by ``kind`` of
      ``<Kind>Job {..., input: <request model>, result: <result model>}``,
    - ``summary``: an item of ``GET /api/v1/jobs`` (no input, no result)."""
    from typing import Annotated, Literal, Union

    from pydantic import Field, create_model

    from app.schemas.jobs import JobCreateBase, JobOutBase

    names = tuple(kind_names())
    key = tuple((n, id(KINDS[n].request_model), id(KINDS[n].result_model)) for n in names)
    if key in _MODELS:
        return _MODELS[key]
    kind_enum = Literal[names]  # type: ignore[valid-type]
    creates, jobs = [], []
    for n in names:
        k = KINDS[n]
        tag = Literal[n]  # type: ignore[valid-type]
        creates.append(create_model(
            f"{_camel(n)}JobCreate", __base__=JobCreateBase, __doc__=f"Submit a job of kind {n}: {k.description}",
            kind=(tag, Field(description="job kind")),
            input=(k.request_model, Field(description=f"the {n} request (validated with the kind's physical checks)"))))
        result_t = k.result_model if k.result_model is not None else dict[str, Any]
        jobs.append(create_model(
            f"{_camel(n)}Job", __base__=JobOutBase, __doc__=f"A job of kind {n} with its input and (when succeeded) result",
            kind=(tag, Field(description="job kind")),
            input=(k.request_model | None, Field(None, description="the canonical input (GET of one job)")),
            result=(result_t | None, Field(None, description="when succeeded"))))
    create = Annotated[Union[tuple(creates)], Field(discriminator="kind")]  # noqa: UP007
    job = Annotated[Union[tuple(jobs)], Field(discriminator="kind")]  # noqa: UP007
    summary = create_model("JobSummary", __base__=JobOutBase, __doc__="A job as listed (without input and result)",
                           kind=(kind_enum, Field(description="job kind")))
    out = {"kind": kind_enum, "create": create, "job": job, "summary": summary, "names": names}
    _MODELS[key] = out
    return out
