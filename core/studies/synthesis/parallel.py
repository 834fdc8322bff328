"""Pass 1 of the synthesis on several cores: the exact model on sample blocks, shared between the
driver process and a pool of spawned helpers, results in block order (docs/theory.md section 10).

Each block is evaluated by the same function on the same samples as in the serial path, so the
results are identical (bit for bit on one machine), whatever the number of workers and whichever
process evaluated a block; the driver consumes them in block order, so the accumulated fit is the
serial one.

Scheduling with ``workers`` = W: W - 1 helper processes, each kept at most two blocks ahead (one
running, one queued, so a helper does not idle while the driver is busy), and the driver itself
evaluates the next block whenever the oldest block in flight is not finished. A spawned helper pays
its imports (numpy, scipy: 1-2 s of CPU) before its first block; the driver works meanwhile, so that
cost is hidden instead of waited for, and the blocks are shared out by whoever is free. At most
``W + 2`` blocks are held at once (bounded memory).

Start method: ``fork`` where the OS has it and the driver runs no other Python thread (a script, the
bench: the helper starts in milliseconds, inherits the imports and does not re-run the caller's main
module), else ``spawn`` (a threaded server: forking a process with other threads is unsafe). A block
whose helper died (e.g. a spawned helper that could not import the caller's unguarded main module) is
evaluated by the driver (with a HelperLostWarning): the result is the same, only slower.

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
#: Blocks each helper holds at most (one running, one queued).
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


def evaluate_blocks(base: HeadOnParams, blocks: Iterable[Mapping[str, np.ndarray]], *, workers: int = 1,
                    **kw) -> Iterator[tuple[Mapping[str, np.ndarray], ExactBatch]]:
    """(samples, evaluate_exact(base, samples, **kw)) for each block, in order.

    ``workers`` > 1: the driver and ``workers - 1`` helper processes share the blocks (module docstring).
    """
    if workers <= 1:
        for smp in blocks:
            yield smp, evaluate_exact(base, smp, **kw)
        return
    helpers = workers - 1
    cap = workers + 2
    pool = ProcessPoolExecutor(max_workers=helpers, mp_context=multiprocessing.get_context(start_method()))
    broken = False
    try:
        pending: deque = deque()  # (samples, Future or ExactBatch), in block order
        it = iter(blocks)
        exhausted = False

        def take():
            nonlocal exhausted
            smp = None if exhausted else next(it, None)
            exhausted = smp is None
            return smp

        while True:
            # keep every helper fed
            remote = sum(1 for _, r in pending if isinstance(r, Future) and not r.done())
            while not broken and remote < helpers * _HELPER_DEPTH and len(pending) < cap and (smp := take()) is not None:
                try:
                    pending.append((smp, pool.submit(evaluate_exact, base, smp, **kw)))
                except BrokenProcessPool:
                    broken = True
                    warnings.warn("a helper process died; pass 1 goes on in this process", HelperLostWarning)
                    pending.append((smp, evaluate_exact(base, smp, **kw)))
                remote += 1
            if not pending:
                return
            smp, res = pending[0]
            if isinstance(res, Future) and not res.done() and len(pending) < cap and (mine := take()) is not None:
                # the oldest block is still with a helper: evaluate the next one here meanwhile
                pending.append((mine, evaluate_exact(base, mine, **kw)))
                continue
            pending.popleft()
            if isinstance(res, Future):
                try:
                    res = res.result()
                except BrokenProcessPool:  # a helper died: the driver evaluates the block (same result)
                    if not broken:
                        warnings.warn("a helper process died; pass 1 goes on in this process", HelperLostWarning)
                    broken = True
                    res = evaluate_exact(base, smp, **kw)
            yield smp, res
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
