"""The synthesis driver: sample, solve, fit, second pass, percentiles (docs/theory.md section 10).

Pass 1 evaluates the exact model block by block, serially or shared with helper processes
(core.studies.synthesis.parallel; identical results, in block order), and accumulates the fit;
pass 2 redraws the samples (no solver) for the residuals.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields

import numpy as np

from core.headon.system import HeadOnParams, PhysicalInputError
from core.studies.synthesis.exact import TARGETS, TERMS, _check_structure, term_values
from core.studies.synthesis.fit import ErrorPercentiles, _check_spread, _percentiles_of_error
from core.studies.synthesis.formula import format_formula
from core.studies.synthesis.parallel import evaluate_blocks, resolve_workers
from core.studies.synthesis.sampling import BLOCK, Range, case_batch, sample_blocks, validate_ranges

#: Largest sample count accepted (docs/api.md: up to 10^5 synchronously, up to 10^7 as a job).
MAX_SAMPLES = 10**7


class SynthesisCancelled(Exception):
    """Raised when the ``cancel`` hook returned True; no result."""


@dataclass(frozen=True)
class Eq61Comparison:
    """Eq 61, the one-line formula (core.headon.one_line), on the same accepted samples; only for the normal-force target."""

    error_percent: ErrorPercentiles
    in_validity_range_fraction: float  # share of the fitted samples inside eq 61's stated range


@dataclass(frozen=True)
class SynthesisResult:
    """Fitted rule F [target unit: N or N m] = coefficient * prod(term_k ^ exponents_k), terms in SI."""

    target: str
    terms: tuple[str, ...]
    coefficient: float
    exponents: tuple[float, ...]
    coefficient_conservative: float
    conservative_quantile: float
    formula: str
    r2: float  # of ln F
    rank: int  # of the design matrix [1, ln t]; < K + 1 means collinear terms (minimum-norm exponents)
    samples: int  # requested
    fitted: int  # accepted and fitted
    refused: int
    refusals: dict[str, int]
    error_percent: ErrorPercentiles
    error_percent_conservative: ErrorPercentiles
    eq61: Eq61Comparison | None
    sampling: str
    seed: int  # the seed used (drawn fresh and reported when None was given)
    ranges: dict[str, Range]
    mass_distribution: str
    solve_seconds: float  # pass 1: wall time the driver waited on the exact model (all of it when serial)
    total_seconds: float
    warnings: tuple[str, ...] = ()


def synthesize_rule(
    base: HeadOnParams,
    ranges: Mapping[str, Range],
    *,
    target: str = "fmax_normal_n",
    terms: Sequence[str] = ("kappa", "sin_stem_angle", "displacement_buoyancy", "speed_m_s"),
    samples: int = 100_000,
    sampling: str = "sobol",
    seed: int | None = 1,
    conservative_quantile: float = 0.95,
    mass_distribution: str = "consistent",
    table=None,
    progress: Callable[[float], None] | None = None,
    cancel: Callable[[], bool] | None = None,
    block: int = BLOCK,
    workers: int | None = None,
) -> SynthesisResult:
    """Fit F = C prod t_k^e_k to the exact model over ``ranges`` of ``base`` (docs/theory.md §10).

    ln F = ln C + sum_k e_k ln t_k by least squares (numpy.linalg.lstsq on the QR factor of
    [1, ln t_1 .. ln t_K]); r^2 = 1 - SSE / SST of ln F; e = 100 (F_rule / F_exact - 1) [%];
    C_q = C exp(quantile_q(ln F_exact - ln F_rule)). ``progress(fraction)`` is called after each
    block, ``cancel()`` before each (True raises SynthesisCancelled). Peak memory: 9 bytes per
    sample plus one block's working set per process (see the package docstring). ``workers``: processes
    for the exact model in pass 1, this one included (core.studies.synthesis.parallel.resolve_workers;
    None: 2 from 2^18 samples on a machine with 2+ usable cores, else 1); the result does not depend on it.
    """
    t0 = time.perf_counter()
    rng = validate_ranges(ranges)
    terms = tuple(terms)
    if not terms:
        raise PhysicalInputError("terms", "give at least one term")
    if len(set(terms)) != len(terms):
        raise PhysicalInputError("terms", "a term is listed twice")
    for t in terms:
        if t not in TERMS:
            raise PhysicalInputError("terms", f"unknown term {t!r}; use one of {', '.join(TERMS)}")
    if target not in TARGETS:
        raise PhysicalInputError("target", f"target must be one of {', '.join(TARGETS)}")
    samples = int(samples)
    if not len(terms) + 2 <= samples <= MAX_SAMPLES:
        raise PhysicalInputError("samples", f"samples must be between {len(terms) + 2} and {MAX_SAMPLES}")
    if not 0.0 < conservative_quantile < 1.0:
        raise PhysicalInputError("conservative_quantile", "conservative_quantile must lie in (0, 1)")
    _check_structure(base, mass_distribution, table)
    if seed is None:  # both passes must draw the same samples: fix a fresh seed and report it
        seed = int(np.random.SeedSequence().entropy % 2**63)
    k = len(terms)
    y_store = np.empty(samples, dtype=np.float32)  # ln F - y_ref, then the residual in place
    d61_store = np.empty(samples, dtype=np.float32)  # ln F_61 - ln F_exact
    ok_store = np.zeros(samples, dtype=bool)
    in61 = 0
    refusals: dict[str, int] = {}
    r_fac = np.zeros((0, k + 2))  # running R of [1, ln t - x_ref | ln F - y_ref]
    x_ref = y_ref = None
    lmin = np.full(k, np.inf)
    lmax = np.full(k, -np.inf)
    s1 = s2 = 0.0
    n_blocks = -(-samples // block)
    solve_s = 0.0
    pos = 0
    n_workers = resolve_workers(workers, samples)

    def checked_blocks():
        for b, smp in enumerate(sample_blocks(rng, samples, sampling=sampling, seed=seed, block=block)):
            if b == 0:
                # a term that does not vary is refused before any solving (checked again over all samples)
                _check_spread(terms, np.log(np.abs(term_values(case_batch(base, smp), terms)) + 1e-300), None, None)
            yield smp

    exact = evaluate_blocks(base, checked_blocks(), workers=n_workers, target=target, terms=terms,
                            mass_distribution=mass_distribution, table=table)
    try:
        for b in range(n_blocks):
            if cancel is not None and cancel():
                raise SynthesisCancelled("rule synthesis cancelled")
            ts = time.perf_counter()
            smp, ex = next(exact)  # wall time waited on the exact model (all of it when serial)
            solve_s += time.perf_counter() - ts
            m = len(next(iter(smp.values())))
            for key, v in ex.refusals.items():
                refusals[key] = refusals.get(key, 0) + v
            ok = ex.accepted
            sl = slice(pos, pos + m)
            ok_store[sl] = ok
            y = np.log(ex.target)
            lt = np.log(ex.terms)
            if ok.any():
                if x_ref is None:
                    x_ref = np.mean(lt[ok], axis=0)
                    y_ref = float(np.mean(y[ok]))
                lo, hi = np.min(lt[ok], axis=0), np.max(lt[ok], axis=0)
                lmin, lmax = np.minimum(lmin, lo), np.maximum(lmax, hi)
                a = np.column_stack([np.ones(int(ok.sum())), lt[ok] - x_ref, y[ok] - y_ref])
                r_fac = np.linalg.qr(np.vstack([r_fac, a]), mode="r")
                d = y[ok] - y_ref
                s1 += float(d.sum())
                s2 += float(d @ d)
                in61 += int(np.sum(ex.eq61_in_range & ok))
            y_store[sl] = np.where(ok, y - (y_ref or 0.0), np.nan)
            with np.errstate(invalid="ignore", divide="ignore"):
                d61_store[sl] = np.log(ex.eq61_n) - y
            pos += m
            if progress is not None:
                progress(0.95 * (b + 1) / n_blocks)
    finally:
        exact.close()  # shuts the pool down (cancels blocks in flight after an error or a cancel)
    n_fit = int(ok_store.sum())
    n_refused = samples - n_fit
    if n_fit < k + 2:
        raise PhysicalInputError("ranges", f"only {n_fit} of {samples} samples could be solved (refusals: {refusals}); "
                                           "too few to fit")
    _check_spread(terms, None, lmin, lmax)
    rx = r_fac[: k + 1, : k + 1]
    ry = r_fac[: k + 1, k + 1]
    sol, _, rank, _ = np.linalg.lstsq(rx, ry, rcond=None)
    e = sol[1:]
    ln_c = y_ref + sol[0] - float(e @ x_ref)
    # pass 2: the same samples again (no solver): residuals r = ln F_exact - ln F_rule in place
    pos = 0
    sse = 0.0
    for b, smp in enumerate(sample_blocks(rng, samples, sampling=sampling, seed=seed, block=block)):
        if cancel is not None and cancel():
            raise SynthesisCancelled("rule synthesis cancelled")
        m = len(next(iter(smp.values())))
        sl = slice(pos, pos + m)
        ok = ok_store[sl]
        lt = np.log(term_values(case_batch(base, smp), terms)[ok])
        resid = (y_store[sl][ok].astype(float) + y_ref) - (ln_c + lt @ e)
        sse += float(resid @ resid)
        y_store[sl][ok] = resid
        pos += m
        if progress is not None:
            progress(0.95 + 0.05 * (b + 1) / n_blocks)
    # the fitted residuals: y_store itself when nothing was refused, else a compact copy (4 B per fitted sample)
    r = y_store if n_fit == samples else y_store[ok_store]
    del y_store
    sst = s2 - s1 * s1 / n_fit
    r2 = 1.0 - sse / sst if sst > 0 else float("nan")
    q_r = float(np.quantile(r, conservative_quantile, overwrite_input=True))  # partitions r in place, no copy
    err = _percentiles_of_error(r)
    err_q = ErrorPercentiles(**{f.name: 100.0 * ((1.0 + getattr(err, f.name) / 100.0) * np.exp(q_r) - 1.0)
                                 for f in fields(ErrorPercentiles)})
    del r
    coefficient = float(np.exp(ln_c))
    eq61 = None
    if target == "fmax_normal_n":
        d61 = d61_store if n_fit == samples else d61_store[ok_store]
        del d61_store
        eq61 = Eq61Comparison(_percentiles_of_error(np.negative(d61, out=d61)), in61 / n_fit)
    warn = []
    if rank < k + 1:
        warn.append(f"the terms are collinear over these ranges (rank {rank} of {k + 1}): the exponents are the "
                    "minimum-norm solution and not unique")
    if n_refused:
        warn.append(f"{n_refused} of {samples} samples were refused by the model and not fitted: {refusals}")
    if progress is not None:
        progress(1.0)
    return SynthesisResult(
        target=target, terms=terms, coefficient=coefficient, exponents=tuple(float(v) for v in e),
        coefficient_conservative=float(coefficient * np.exp(q_r)), conservative_quantile=float(conservative_quantile),
        formula=format_formula(target, terms, coefficient, e), r2=float(r2), rank=int(rank), samples=samples,
        fitted=n_fit, refused=n_refused, refusals=refusals, error_percent=err, error_percent_conservative=err_q,
        eq61=eq61, sampling=sampling, seed=seed, ranges=rng, mass_distribution=mass_distribution,
        solve_seconds=solve_s, total_seconds=time.perf_counter() - t0, warnings=tuple(warn),
    )
