"""Design-rule synthesis: fit a rule of eq 61's form to the exact head-on model (docs/theory.md §10).

The rule is a product of powers of dimensional SI terms t_k,

    F_rule = C prod_k t_k^e_k,   ln F_rule = ln C + sum_k e_k ln t_k,

fitted by linear least squares in log space over samples of the exact analytical model (docs/theory.md §2-3) drawn from ranges of a base case. Reported: r^2 of ln F, the rule's error
e = 100 (F_rule / F_exact - 1) [%] as min, p5, p50, p95, max, the conservative coefficient
C_q = C exp(quantile_q(r)), r = ln F_exact - ln F_rule, and eq 61's error on the same samples.

Memory is bounded: samples are drawn, solved and fitted in blocks of ``BLOCK`` cases (2^16).
Pass 1 solves each block, updates a QR factor of [1, ln t - ln t_ref | ln F - ln F_ref] (a tall-
skinny QR, so the fit is numpy.linalg.lstsq on the (K+2)-row factor, numerically the same as lstsq
on all rows) and keeps per sample only ln F_exact - ln F_ref (float32), ln F_61 - ln F_exact
(float32) and an accepted flag (bool): 9 bytes per sample, 90 MB for 10^7 samples. Pass 2 draws
the same samples again (cheap: no solver), recomputes the terms and the residuals into the first
array in place, and takes the percentiles there (np.percentile with overwrite_input, no copy;
exact order statistics, no streaming approximation). One block's working set is about 50-60 MB
(tracemalloc, ARCTIC with one mode, 2^16 cases), freed before the percentiles; with refused
samples the fitted residuals are compacted (4 bytes per fitted sample). Peak of numpy arrays for
10^7 samples: about 90 MB kept + 60 MB one block = 150 MB, independent of n beyond the 9 B/sample.
float32 of a centred log carries about 1e-7 absolute, i.e. 1e-5 % on an error percentage.

Sampling: the unit cube is drawn block by block: ``sobol`` (scrambled, scipy.stats.qmc; one
sequence continued over the blocks, identical to one draw of n), ``lhs`` (scipy.stats.qmc
LatinHypercube, stratified within each block of ``BLOCK`` samples, one child seed per block) or
``random`` (numpy Generator, one child seed per block). The result depends only on the seed, the
method, n and the ranges. Each range is uniform in the value or, with ``log``, in its logarithm.

Ranged variables (SI, core names): the float fields of HeadOnParams (``length_m``, ``mass_kg``,
``waterplane_area_m2``, ``stem_angle_rad``, ``waterline_angle_rad``, ``keq_n_m``, ``speed_m_s``,
``friction``, ``added_mass_surge``, ``added_mass_heave``, ``pitch_gyradius``,
``waterplane_gyradius``, ``hull_stiffness_lambda``), the floe's ``floe.diameter_m``,
``floe.thickness_m``, ``floe.density_kg_m3``, plus ``kappa`` (sets keq = kappa rho_w g Awp after
scaling, eq 52) and ``geosim_scale`` s (L s, M s^3, Awp s^2; as the sweep; keq and lambda kept
unless ranged, so with a given keq kappa falls as 1/s^2).

Samples the model refuses are not fitted but counted by reason: ``friction_lock`` (G_mu1 <= 0,
eq 13), ``floe_not_plate`` (D < 2 H, eqs 31-37), ``floe_edge_factor`` (G_i <= 0, eq 35),
``kappa_above_limit`` (kappa > MAX_KAPPA), ``gyradius_outside_consistent_family`` (docs/theory.md §3), ``non_positive`` (a term or the target not > 0, no logarithm), and
``model:<field>`` for any other refusal the solver raises on that case alone, and ``non_finite``
for a case the solver returns without an error but with no finite value (a safeguard: no such case
of the model is known; v = 0 when v is not a term gives Fmax = 0, counted ``non_positive``): the
counts add up to the number refused.

Layout (one idea per module): ``sampling`` (ranges, unit-cube blocks, case_batch), ``exact`` (terms,
the exact model per block, refusals), ``fit`` (error percentiles, the term-spread check),
``formula`` (F_rule, its text, eq 61's coefficient and exponents), ``parallel`` (pass 1 shared
with helper processes, identical results), ``rule`` (synthesize_rule: the two passes). Import from
this package: ``from core.studies.synthesis import synthesize_rule, Range, ...``.
"""

from __future__ import annotations

from core.studies.synthesis.exact import (
    MOMENT_CHUNK,
    MOMENT_STATIONS,
    TARGETS,
    TERMS,
    ExactBatch,
    evaluate_exact,
    floe_mass_kg,
    term_values,
)
from core.studies.synthesis.fit import TERM_SPREAD_MIN, ErrorPercentiles
from core.studies.synthesis.formula import EQ61_COEFFICIENT, EQ61_EXPONENTS, format_formula, rule_value
from core.studies.synthesis.parallel import (
    AUTO_MIN_SAMPLES,
    AUTO_WORKERS,
    PARALLEL_MIN_SAMPLES,
    evaluate_blocks,
    resolve_workers,
    usable_cores,
)
from core.studies.synthesis.rule import (
    MAX_SAMPLES,
    Eq61Comparison,
    SynthesisCancelled,
    SynthesisResult,
    synthesize_rule,
)
from core.studies.synthesis.sampling import (
    BLOCK,
    SAMPLINGS,
    VARIABLES,
    Range,
    case_batch,
    draw_samples,
    sample_blocks,
    validate_ranges,
)

__all__ = [
    "AUTO_MIN_SAMPLES", "AUTO_WORKERS", "BLOCK", "EQ61_COEFFICIENT", "EQ61_EXPONENTS", "MAX_SAMPLES", "MOMENT_CHUNK",
    "MOMENT_STATIONS",
    "PARALLEL_MIN_SAMPLES", "SAMPLINGS", "TARGETS", "TERMS", "TERM_SPREAD_MIN", "VARIABLES",
    "Eq61Comparison", "ErrorPercentiles", "ExactBatch", "Range", "SynthesisCancelled", "SynthesisResult",
    "case_batch", "draw_samples", "evaluate_blocks", "evaluate_exact", "floe_mass_kg", "format_formula",
    "resolve_workers", "rule_value", "sample_blocks", "synthesize_rule", "term_values", "usable_cores", "validate_ranges",
]
