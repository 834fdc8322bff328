"""Pass 1 of the synthesis on several cores: the exact model on sample blocks in a pool of spawned
processes, results in block order (docs/theory.md section 10).

Each block is evaluated by the same function on the same samples as in the serial path, so the
results are identical (bit for bit on one machine), whatever the number of workers; the driver
consumes them in block order, so the accumulated fit is the serial one. At most ``workers + 1``
blocks are in flight (bounded memory). The pool is used for ``samples >= PARALLEL_MIN_SAMPLES``
(below, spawning ~1-2 s of imports per worker costs more than it saves).
"""

from __future__ import annotations

import multiprocessing
from collections import deque
from collections.abc import Iterable, Iterator, Mapping
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from core.headon.system import HeadOnParams, PhysicalInputError
from core.studies.synthesis.exact import ExactBatch, evaluate_exact

#: Sample count from which synthesize_rule evaluates blocks in a process pool by default (2^17: two blocks).
PARALLEL_MIN_SAMPLES = 2**17
#: Environment variable that overrides the default number of workers (1 = always serial).


def resolve_workers(workers: int | None, samples: int) -> int:
    """Number of processes for pass 1: serial (1) unless ``workers`` > 1 is asked for and there are at
    least PARALLEL_MIN_SAMPLES samples. Serial is the default: a spawned worker pays its imports
    (1-2 s) and the pool only wins on idle cores; the caller (a job, the bench) decides."""
    if workers is None:
        return 1
    workers = int(workers)
    if workers < 1:
        raise PhysicalInputError("workers", "workers must be >= 1")
    return workers if samples >= PARALLEL_MIN_SAMPLES else 1


def evaluate_blocks(base: HeadOnParams, blocks: Iterable[Mapping[str, np.ndarray]], *, workers: int = 1,
                    **kw) -> Iterator[tuple[Mapping[str, np.ndarray], ExactBatch]]:
    """(samples, evaluate_exact(base, samples, **kw)) for each block, in order; ``workers`` > 1 spawns a pool."""
    if workers <= 1:
        for smp in blocks:
            yield smp, evaluate_exact(base, smp, **kw)
        return
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))
    try:
        pending: deque = deque()
        it = iter(blocks)
        exhausted = False
        while True:
            while not exhausted and len(pending) < workers + 1:
                smp = next(it, None)
                if smp is None:
                    exhausted = True
                    break
                pending.append((smp, pool.submit(evaluate_exact, base, smp, **kw)))
            if not pending:
                return
            smp, fut = pending.popleft()
            yield smp, fut.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
