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


KINDS: dict[str, JobKind] = {}


def register_kind(name: str, request_model: type[BaseModel], run_fn: RunFn, check: Callable[[Any], None] | None = None,
                  description: str = "", split: SplitFn | None = None, merge: MergeFn | None = None) -> JobKind:
    """Register (or replace) a job kind. ``check(request)`` may raise an error with a ``field``
    attribute (ShoulderInputError, PhysicalInputError): the submission then gets a 422 naming
    ``input.<field>``, so a bad case never reaches a worker.

    ``split(request, n)`` (optional) cuts a big request into chunk requests of the same model (at most
    ``n`` cases each, with a progress weight); the chunks run as separate tasks (``run_fn`` on each)
    and ``merge(request, results)`` (run by the service) assembles the job's result. A kind without
    ``split`` runs as one chunk. The chunk plan depends only on the request and FMAX_JOB_CHUNK_CASES,
    so the local pool and a Dask cluster compute exactly the same chunks."""
    k = JobKind(name, request_model, run_fn, check, description or (request_model.__doc__ or "").strip().split("\n")[0],
                split, merge)
    KINDS[name] = k
    return k


def get_kind(name: str) -> JobKind | None:
    from app.jobs import kinds  # noqa: F401  (the built-in and added kinds register on import)

    return KINDS.get(name)


def kind_names() -> list[str]:
    from app.jobs import kinds  # noqa: F401

    return sorted(KINDS)
