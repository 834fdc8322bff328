"""Per-request deadline (issue 13, cooperative cancel): a request that overruns FMAX_REQUEST_TIMEOUT_S
stops computing, not only stops being waited for.

``app.observability.ObservabilityMiddleware`` sets a :class:`Deadline` in a context variable before it
calls the application; Starlette runs a synchronous endpoint in anyio's thread pool with a copy of
that context, so the service layer finds the request's deadline with :func:`should_cancel` and hands
it to core as its plain ``should_cancel`` hook (core never imports app). The long computations poll
it between chunks and stop by raising their cancel exception (:data:`CANCELLED`); the middleware
answers the same 503 as the timeout and counts the stopped computation
(``fmax_requests_cancelled_total``). Outside a request (jobs, CLI, tests) there is no deadline and
:func:`should_cancel` is None: nothing is polled.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field

from core.headon.numerical.limits import RamCancelled
from core.shoulder.model.case import SimulationCancelled
from core.studies.sweep import SweepCancelled
from core.studies.synthesis.rule import SynthesisCancelled


class RequestCancelled(Exception):
    """A synchronous computation stopped because its request's deadline passed (answered 503)."""


#: the exceptions by which a computation stops at its hook: the middleware answers them with 503
CANCELLED: tuple[type[BaseException], ...] = (RequestCancelled, SweepCancelled, RamCancelled, SynthesisCancelled,
                                              SimulationCancelled)


@dataclass
class Deadline:
    """The end (``time.monotonic()``) of one request's computing time."""

    timeout_s: float
    t_end: float = field(default=0.0)
    polls: int = 0  # how often a computation asked (cheap; shows that the hook is reached)

    def __post_init__(self):
        if not self.t_end:
            self.t_end = time.monotonic() + self.timeout_s

    def expired(self) -> bool:
        self.polls += 1
        return time.monotonic() >= self.t_end

    def check(self) -> None:
        """Raise :class:`RequestCancelled` when the deadline has passed."""
        if self.expired():
            raise RequestCancelled(f"the request did not finish within {self.timeout_s:g} s")


_CURRENT: ContextVar[Deadline | None] = ContextVar("fmax_request_deadline", default=None)


def current() -> Deadline | None:
    """The deadline of the request being served in this context (None outside a request)."""
    return _CURRENT.get()


def should_cancel() -> Callable[[], bool] | None:
    """The ``should_cancel`` hook of the current request for core (None outside a request)."""
    d = _CURRENT.get()
    return None if d is None else d.expired


def hook(given: Callable[[], bool] | None) -> Callable[[], bool] | None:
    """``given`` (a job's hook) if not None, else the current request's (or None)."""
    return given if given is not None else should_cancel()


@contextmanager
def deadline(timeout_s: float) -> Iterator[Deadline]:
    """Run the block (and what it starts with a copy of this context) under a deadline ``timeout_s`` from now."""
    d = Deadline(timeout_s)
    token = _CURRENT.set(d)
    try:
        yield d
    finally:
        _CURRENT.reset(token)


__all__ = ["CANCELLED", "Deadline", "RequestCancelled", "current", "deadline", "hook", "should_cancel"]
