"""core/headon/numerical/contact.py: the three solvers of the split a u^n + k u = k delta (eqs 5, 65).

Checked against a root taken in the test by bisection in 28-digit decimal arithmetic, including the first
instants of a contact (delta of 1e-12 .. 2e-11 m, soft crushing near n = 2, C2 ~ 0.01), where rounding in
psi(F) throws the Newton step on F out of its bracket and the bisection safeguard takes over. The
documented cost is checked too (module docstring: the Newton on F needs "2-4 iterations in practice"; the
warm Newton on u: "one Newton step usually suffices"): iterations are counted through the solvers' own
convergence test (np.all on the converged mask, once per pass) or, for the scalar twin, through its one
division f / a per pass. Batches reproduce one-element batches bit for bit (converged elements frozen).
"""

from __future__ import annotations

from decimal import Decimal, localcontext

import numpy as np
import pytest

from core.headon.numerical import contact
from core.headon.numerical.contact import (
    load_force_n,
    load_force_scalar_n,
    load_force_warm_n,
)

K_ICE = 2.0e10
GRID = [(d, a, n, K_ICE) for a in (3.0e6, 4.0e8, 1.0e10) for n in (0.2, 0.6, 1.4, 1.9)
        for d in (1e-8, 1e-4, 1e-2, 0.5, 4.0)]
# contact start: delta ~ 1e-12 m, soft crushing, n near 2, stiff ice (F ~ 1e-17 N << k delta ~ 0.1 N)
START = [(1.98e-11, 1.09e6, 1.9838, 3.66e10), (4.19e-12, 4.24e6, 1.9798, 8.14e10),
         (2.9e-12, 2.38e6, 1.9838, 7.91e10), (1.0e-11, 3.0e6, 1.98, 2.0e10), (2.0e-12, 3.0e6, 1.98, 2.0e10),
         (1.0e-12, 1.0e6, 1.99, 5.0e10)]


def _decimal_root(d, a, n, k):
    """F of a u^n + k u = k d by 72 bisections of u over [0, d] in 28-digit decimals (u to d 2^-72);
    F = k (d - u) where u < d / 2 (stiff crushing), else a u^n, so that F keeps ~20 digits either way."""
    with localcontext() as ctx:
        ctx.prec = 28
        D, A, N, K = (Decimal(float(x)) for x in (d, a, n, k))
        lo, hi = Decimal(0), D
        for _ in range(72):
            u = (lo + hi) / 2
            if A * u**N + K * (u - D) > 0:
                hi = u
            else:
                lo = u
        u = (lo + hi) / 2
        return float(K * (D - u)) if u < D / 2 else float(A * u**N)


REF = {c: _decimal_root(*c) for c in GRID + START}


class _CountingNumpy:
    """numpy for core.headon.numerical.contact, counting np.all (the solvers' convergence test)."""

    def __init__(self):
        self.alls = 0

    def __getattr__(self, name):
        return getattr(np, name)

    def all(self, x):
        self.alls += 1
        return np.all(x)


def _passes(monkeypatch, fn, *args):
    """(number of np.all calls, result) of one solver call."""
    counter = _CountingNumpy()
    monkeypatch.setattr(contact, "np", counter)
    out = fn(*args)
    monkeypatch.setattr(contact, "np", np)
    return counter.alls, out


class _CountingA(float):
    """A crushing coefficient a that counts the divisions f / a (one per pass of the scalar Newton)."""

    divisions = 0

    def __rtruediv__(self, other):
        type(self).divisions += 1
        return other / float(self)


def _arrays(cases):
    return tuple(np.array(x, dtype=float) for x in zip(*cases))


@pytest.mark.parametrize("cases", [GRID, START], ids=["grid", "contact_start"])
def test_every_solver_matches_the_extended_precision_root(cases):
    """All three solvers give the decimal root to 1e-14 relative (~45 ulp: psi(F) is evaluated as
    k (F/a)^(1/n) - k delta, which cancels to ~1e-16 k delta): soft to stiff crushing, n = 0.2 .. 1.99,
    delta from 1e-12 m (contact start, bisection branch) to 4 m; cold and (poorly) warm starts."""
    d, a, n, k = _arrays(cases)
    ref = np.array([REF[c] for c in cases])
    f = load_force_n(d, a, n, k)
    np.testing.assert_allclose(f, ref, rtol=1e-14, atol=0)
    for e_prev in (np.zeros(d.size), 0.5 * ref / k, 1.5 * ref / k):
        fw, e = load_force_warm_n(d, a, n, k, e_prev)
        np.testing.assert_allclose(fw, ref, rtol=1e-14, atol=0)
        np.testing.assert_allclose(e, ref / k, rtol=1e-14, atol=0)
    fs = [load_force_scalar_n(*c) for c in cases]
    np.testing.assert_allclose(fs, ref, rtol=1e-14, atol=0)


def test_newton_on_f_needs_the_documented_few_iterations(monkeypatch):
    """Newton on F from the series start, one case at a time over the grid (a = 3e6 .. 1e10, n = 0.2 .. 1.9,
    delta = 1e-8 .. 4 m): at most 5 passes for any case and 2-3 on average (docstring: 2-4 in practice);
    the scalar twin takes the same number of passes."""
    vec, sca = [], []
    for d, a, n, k in GRID:
        passes, _ = _passes(monkeypatch, load_force_n, np.array([d]), a, n, k)
        vec.append(passes)
        _CountingA.divisions = 0
        load_force_scalar_n(d, _CountingA(a), n, k)
        sca.append(_CountingA.divisions)
    assert max(vec) <= 5 and 2.0 <= np.mean(vec) <= 3.0, vec
    assert sca == vec


def test_newton_on_f_recovers_by_bisection_at_contact_start(monkeypatch):
    """At contact start (delta ~ 1e-12 m) the Newton steps leave the bracket by rounding and the solver
    bisects: still at most 12 passes per case (a bisection halves the bracket, a Newton step would not),
    the scalar twin the same count to within 2 passes, and both solve to 1e-14 (the decimal root)."""
    for c in START:
        passes, f = _passes(monkeypatch, load_force_n, np.array([c[0]]), *c[1:])
        _CountingA.divisions = 0
        fs = load_force_scalar_n(c[0], _CountingA(c[1]), c[2], c[3])
        assert passes <= 12, (c, passes)
        assert abs(_CountingA.divisions - passes) <= 2, (c, passes, _CountingA.divisions)
        assert float(f[0]) == pytest.approx(REF[c], rel=1e-14)
        assert fs == pytest.approx(REF[c], rel=1e-14)


def test_closed_form_exponents_skip_the_newton_iteration(monkeypatch):
    """n = 1 (eq 38) and n = 2 (the quadratic's root) take their closed forms: no pass of the Newton on F
    in load_force_n and its scalar twin, a single (idle) pass of the warm loop, no fall back."""
    d = np.array([1e-6, 1e-3, 0.2, 3.0])
    for n in (1.0, 2.0):
        passes, f = _passes(monkeypatch, load_force_n, d, 3.0e6, n, K_ICE)
        assert passes == 0
        _CountingA.divisions = 0
        for x in d:
            load_force_scalar_n(float(x), _CountingA(3.0e6), n, K_ICE)
        assert _CountingA.divisions == 0
        full = [np.full(d.size, x) for x in (3.0e6, n, K_ICE)]
        passes, (fw, _) = _passes(monkeypatch, load_force_warm_n, d, *full, np.zeros(d.size))
        assert passes == 2  # one pass of the loop, one test for the fall back
        np.testing.assert_array_equal(fw, f)


def test_warm_newton_on_u_needs_one_or_two_steps_when_the_ice_is_stiffer(monkeypatch):
    """Where k_ice is at least 4 times the crushing's secant stiffness a delta^(n-1) (g(u) nearly linear,
    docstring of load_force_warm_n), the warm Newton on u stops after 1 step from the exact elastic part,
    and after at most 2 from the previous RK4 stage's (delta 1 % further) or from the cold series start
    (passes counted by np.all, one per pass plus one for the fall back test)."""
    soft = [c for c in GRID if c[1] * c[0] ** (c[2] - 1.0) <= 0.25 * c[3]]
    assert len(soft) >= 35  # most of the grid: the ram regime
    for d, a, n, k in soft:
        one = [np.array([x]) for x in (a, n, k)]
        exact = REF[(d, a, n, k)] / k
        for delta, e_prev, most in ((d, exact, 1), (1.01 * d, exact, 2), (d, 0.0, 2)):
            passes, _ = _passes(monkeypatch, load_force_warm_n, np.array([delta]), *one, np.array([e_prev]))
            assert 1 <= passes - 1 <= most, (d, a, n, delta, e_prev)


@pytest.mark.parametrize("solver", ["load_force_n", "load_force_warm_n"])
def test_batch_equals_one_element_batches_bit_for_bit(solver):
    """A batch mixing fast and slow cases (contact start, stiff crushing, n = 1, 2 closed forms, delta <= 0,
    cold and warm starts) gives exactly the one-element batches' values: converged elements are frozen."""
    cases = GRID + START + [(0.01, 3.0e6, 1.0, K_ICE), (0.01, 3.0e6, 2.0, K_ICE), (0.0, 3.0e6, 1.4, K_ICE),
                            (-1e-3, 3.0e6, 0.6, K_ICE)]
    d, a, n, k = _arrays(cases)
    e0 = np.where(np.arange(d.size) % 3 == 0, 0.0, 0.7 * np.array([REF.get(c, 0.0) for c in cases]) / k)
    if solver == "load_force_n":
        batch = load_force_n(d, a, n, k)
        single = [load_force_n(d[i:i + 1], a[i:i + 1], n[i:i + 1], k[i:i + 1])[0] for i in range(d.size)]
    else:
        batch = load_force_warm_n(d, a, n, k, e0)[0]
        single = [load_force_warm_n(d[i:i + 1], a[i:i + 1], n[i:i + 1], k[i:i + 1], e0[i:i + 1])[0][0]
                  for i in range(d.size)]
    np.testing.assert_array_equal(batch, single)


def _no_fallback(*args):
    raise AssertionError("fell back to the Newton on F")


@pytest.mark.parametrize("case", [(1.0e-8, 4.0e8, 0.6, 2.0e10), (1.22e-13, 8.78e6, 0.652, 7.3e9)],
                         ids=["a4e8_n0.6_d1e-8", "a8.8e6_n0.65_d1.2e-13"])
def test_warm_newton_bisects_to_the_root_where_the_crushing_is_stiffer(monkeypatch, case):
    """Crushing 30-40 times stiffer than the ice (secant a delta^(n-1) / k_ice, contact start): g(u) is far
    from linear, Newton steps leave the bracket [0, delta] and the warm solver bisects, yet converges within
    its own budget (U_NEWTON_MAX_ITER passes, no fall back to the Newton on F) from the cold start and from
    poor starts; the value is the decimal root to 1e-14."""
    d, a, n, k = case
    ref = _decimal_root(*case)
    monkeypatch.setattr(contact, "_newton_force", _no_fallback)
    for e_prev in (0.0, 0.5 * ref / k, 0.9 * ref / k, 1.5 * ref / k, 2.0 * d):
        f, e = load_force_warm_n(*(np.array([x]) for x in (d, a, n, k, e_prev)))
        assert f[0] == pytest.approx(ref, rel=1e-14), e_prev
        assert e[0] == pytest.approx(ref / k, rel=1e-14)


def test_warm_start_outside_zero_delta_is_the_cold_start(monkeypatch):
    """e_prev <= 0 (none) or u0 = delta - e_prev outside (0, delta) (e_prev >= delta) is not a usable start:
    the series start of the cold solver is used instead, so the value is the cold one bit for bit and so is
    the number of passes (soft and stiff crushing, n = 0.2 .. 1.9)."""
    for d, a, n, k in GRID:
        one = [np.array([x]) for x in (d, a, n, k)]
        cold_passes, (cold, _) = _passes(monkeypatch, load_force_warm_n, *one, np.array([0.0]))
        for e_prev in (-1.0, d, 2.0 * d, 10.0):
            passes, (f, _) = _passes(monkeypatch, load_force_warm_n, *one, np.array([e_prev]))
            assert (passes, f[0]) == (cold_passes, cold[0]), (d, a, n, e_prev)


def test_warm_solver_without_indentation_does_no_newton_work(monkeypatch):
    """delta <= 0 (no contact, every exponent, any e_prev): F = 0 and F / k_ice = 0 exactly, every element
    counts as solved from the start, so the loop makes one idle pass and never falls back."""
    d = np.array([0.0, -1e-9, -1e-3, -2.0, 0.0, -0.5])
    n = np.array([0.6, 1.4, 0.2, 1.9, 1.0, 2.0])
    e_prev = np.array([0.0, 1e-4, 0.0, 5.0, 1e-3, 0.0])
    monkeypatch.setattr(contact, "_newton_force", _no_fallback)
    passes, (f, e) = _passes(monkeypatch, load_force_warm_n, d, np.full(6, 3.0e6), n, np.full(6, K_ICE), e_prev)
    assert passes == 2
    np.testing.assert_array_equal(f, np.zeros(6))
    np.testing.assert_array_equal(e, np.zeros(6))


def test_warm_solver_broadcasts_scalars_also_in_the_fall_back(monkeypatch):
    """Stiff crushing (a = 1e10, n = 0.2: the warm Newton on u falls back to the Newton on F for small delta):
    scalar a, n, k_ice, e_prev, or a scalar a alone, broadcast against arrays of delta; the same values as
    full arrays (exact) and the decimal root (1e-14)."""
    d = np.array([1e-8, 1e-4, 1e-2])
    ref = np.array([_decimal_root(x, 1.0e10, 0.2, K_ICE) for x in d])
    full = [np.full(3, x) for x in (1.0e10, 0.2, K_ICE)]
    f_full, _ = load_force_warm_n(d, *full, np.zeros(3))
    np.testing.assert_allclose(f_full, ref, rtol=1e-14)
    for args in ((d, 1.0e10, 0.2, K_ICE, 0.0), (d, 1.0e10, full[1], full[2], np.zeros(3))):
        f, e = load_force_warm_n(*args)
        np.testing.assert_array_equal(f, f_full)
        np.testing.assert_array_equal(e, f_full / K_ICE)
