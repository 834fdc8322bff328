"""Pass 1 of the synthesis on several cores: the exact model on sample blocks, shared between the
driver process and a pool of spawned helpers, results in block order (docs/theory.md section 10).

Each block is evaluated by the same function on the same samples as in the serial path, whatever
the number of workers and whichever process evaluated a piece; the driver consumes them in block
order, so the accumulated fit is the serial one. Not bit for bit, though: a block is solved here in
pieces, and the batch solver's peak-search grid depends on the cases that share a batch, so a value
may differ from the whole block's in its last bits (up to 6e-16 relative seen); the accepted masks
and refusal counts are the same, and the fitted rule agrees to 1e-12 (identical in bench/).

Scheduling with ``workers`` = W: each block is cut into PIECES consecutive slices, evaluated one by
one and joined again (evaluate_exact works case by case, so the joined result is the whole
block's, to the rounding above). W - 1 helper processes are each kept at most two pieces ahead (one running, one
queued, so a helper does not idle while the driver is busy), and the driver itself evaluates the
next piece whenever the oldest block is not finished. A spawned helper pays its imports (numpy,
scipy: 1-2 s of CPU) before its first piece; the driver works meanwhile, so that cost is hidden
instead of waited for, and the pieces go to whoever is free; at the end the driver waits at most for
the helpers' last pieces. At most ``W + 2`` blocks are held at once (bounded memory).

Start method: ``fork`` where the OS has it and the driver runs no other Python thread (a script, the
bench: the helper starts in milliseconds, inherits the imports and does not re-run the caller's main
module), else ``spawn`` (a threaded server: forking a process with other threads is unsafe). A piece
whose helper died (e.g. a spawned helper that could not import the caller's unguarded main module)
is evaluated by the driver (with a HelperLostWarning): the result is the same, only slower.

Default (``workers=None``): W = min(AUTO_WORKERS, usable cores) from AUTO_MIN_SAMPLES samples,
else serial. The choice changes only the time, never the result.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import warnings
from collections import deque
from collections.abc import Iterable, Iterator, Mapping
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

import numpy as np

from core.headon.system import HeadOnParams, PhysicalInputError
from core.studies.synthesis.exact import ExactBatch, evaluate_exact

#: Sample count from which an explicit ``workers`` > 1 is honoured (2^17: two blocks).
PARALLEL_MIN_SAMPLES = 2**17
#: Sample count from which ``workers=None`` shares pass 1 with a helper (2^18: four blocks of 2^16;
#: below, a helper's 1-2 s of imports is comparable with the whole serial run).
AUTO_MIN_SAMPLES = 2**18
#: Processes (driver included) that ``workers=None`` uses at most.
AUTO_WORKERS = 2
#: Pieces a block is cut into for sharing (a quarter block: the driver waits at most ~half a block at the end).
PIECES = 4
#: Pieces each helper holds at most (one running, one queued).
_HELPER_DEPTH = 2


class HelperLostWarning(RuntimeWarning):
    """A helper process died; the driver evaluated its blocks (same result, slower)."""


def usable_cores() -> int:
    """CPUs this process may run on (its affinity mask where the OS has one, else os.cpu_count())."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # no affinity API (macOS, Windows)
        return max(1, os.cpu_count() or 1)


def start_method() -> str:
    """``fork`` when available and the calling process runs no other Python thread, else ``spawn`` (module docstring)."""
    if "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1:
        return "fork"
    return "spawn"


def resolve_workers(workers: int | None, samples: int) -> int:
    """Number of processes for pass 1 (the driver included).

    ``None`` (default): min(AUTO_WORKERS, usable cores) when ``samples`` >= AUTO_MIN_SAMPLES, else 1.
    An explicit ``workers`` >= 1 is used from PARALLEL_MIN_SAMPLES samples (below: 1). The result of
    the synthesis does not depend on it.
    """
    if workers is None:
        return min(AUTO_WORKERS, usable_cores()) if samples >= AUTO_MIN_SAMPLES else 1
    workers = int(workers)
    if workers < 1:
        raise PhysicalInputError("workers", "workers must be >= 1")
    return workers if samples >= PARALLEL_MIN_SAMPLES else 1


def _pieces(smp: Mapping[str, np.ndarray], parts: int) -> list[dict[str, np.ndarray]]:
    """The block cut into at most ``parts`` consecutive slices (views)."""
    m = len(next(iter(smp.values())))
    size = max(1, -(-m // parts))
    return [{k: v[i:i + size] for k, v in smp.items()} for i in range(0, m, size)]


def _join(batches: list[ExactBatch]) -> ExactBatch:
    """One ExactBatch from the batches of consecutive slices (arrays concatenated, refusals summed)."""
    if len(batches) == 1:
        return batches[0]
    refusals: dict[str, int] = {}
    for b in batches:
        for key, v in b.refusals.items():
            refusals[key] = refusals.get(key, 0) + v
    arrays = (np.concatenate([getattr(b, f) for b in batches]) for f in
              ("accepted", "target", "terms", "fmax_normal_n", "eq61_n", "eq61_in_range"))
    return ExactBatch(*arrays, refusals=refusals)


def evaluate_blocks(base: HeadOnParams, blocks: Iterable[Mapping[str, np.ndarray]], *, workers: int = 1,
                    **kw) -> Iterator[tuple[Mapping[str, np.ndarray], ExactBatch]]:
    """(samples, evaluate_exact(base, samples, **kw)) for each block, in order.

    ``workers`` > 1: the driver and ``workers - 1`` helper processes share the blocks' pieces (module docstring).
    """
    if workers <= 1:
        for smp in blocks:
            yield smp, evaluate_exact(base, smp, **kw)
        return
    helpers = workers - 1
    cap = workers + 2
    pool = ProcessPoolExecutor(max_workers=helpers, mp_context=multiprocessing.get_context(start_method()))
    broken = False
    it = iter(blocks)
    exhausted = False
    held: deque = deque()  # (samples, [slot, ...]) per block in order; slot = [piece, None | Future | ExactBatch]
    todo: deque = deque()  # slots not yet given to anyone, in order

    def intake() -> bool:
        nonlocal exhausted
        if exhausted or len(held) >= cap:
            return False
        smp = next(it, None)
        if smp is None:
            exhausted = True
            return False
        slots = [[piece, None] for piece in _pieces(smp, PIECES)]
        held.append((smp, slots))
        todo.extend(slots)
        return True

    def local(slot) -> None:
        slot[1] = evaluate_exact(base, slot[0], **kw)

    def value(slot) -> ExactBatch:
        nonlocal broken
        if isinstance(slot[1], Future):
            try:
                slot[1] = slot[1].result()
            except BrokenProcessPool:  # a helper died: the driver evaluates the piece (same result)
                if not broken:
                    warnings.warn("a helper process died; pass 1 goes on in this process", HelperLostWarning)
                broken = True
                local(slot)
        return slot[1]

    try:
        while True:
            # keep every helper fed
            remote = sum(1 for _, slots in held for s in slots if isinstance(s[1], Future) and not s[1].done())
            while not broken and remote < helpers * _HELPER_DEPTH and (todo or intake()):
                slot = todo.popleft()
                try:
                    slot[1] = pool.submit(evaluate_exact, base, slot[0], **kw)
                except BrokenProcessPool:
                    broken = True
                    warnings.warn("a helper process died; pass 1 goes on in this process", HelperLostWarning)
                    local(slot)
                remote += 1
            if not held and not intake():
                return
            smp, slots = held[0]
            ready = all(s[1] is not None and (not isinstance(s[1], Future) or s[1].done()) for s in slots)
            if not ready and (todo or intake()):
                # the oldest block is still with a helper: evaluate the next piece here meanwhile
                local(todo.popleft())
                continue
            held.popleft()
            yield smp, _join([value(s) for s in slots])  # every slot is assigned: todo holds only later blocks' pieces
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
