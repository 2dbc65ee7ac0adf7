"""Exact rational polynomial arithmetic for the SEA passivity analysis.

Polynomials are tuples of ``fractions.Fraction`` in ascending powers,
``(c0, c1, c2, ...)`` = c0 + c1 x + c2 x^2 + ...; the zero polynomial is ``()``.
Floats enter through ``Fraction(float)``, which is exact, so every sign decision
made here (Routh-Hurwitz, Sturm root counts) is exact for the given float inputs.
No sympy: Sturm sequences and Yun's square-free factorization are written out.
"""
from __future__ import annotations

from fractions import Fraction
from typing import Iterable, Sequence

import numpy as np

Poly = tuple[Fraction, ...]


def poly(coeffs: Iterable[float | int | Fraction]) -> Poly:
    """Build a trimmed exact polynomial from ascending coefficients."""
    return trim(tuple(Fraction(c) for c in coeffs))


def trim(p: Sequence[Fraction]) -> Poly:
    """Drop trailing (highest-power) zero coefficients."""
    n = len(p)
    while n and p[n - 1] == 0:
        n -= 1
    return tuple(p[:n])


def degree(p: Poly) -> int:
    """Degree of p; -1 for the zero polynomial."""
    return len(p) - 1


def add(p: Poly, q: Poly) -> Poly:
    """Return p + q."""
    n = max(len(p), len(q))
    return trim(tuple((p[i] if i < len(p) else 0) + (q[i] if i < len(q) else 0)
                      for i in range(n)))


def scale(p: Poly, c: Fraction | int) -> Poly:
    """Return c * p."""
    return trim(tuple(c * a for a in p))


def sub(p: Poly, q: Poly) -> Poly:
    """Return p - q."""
    return add(p, scale(q, -1))


def mul(*ps: Poly) -> Poly:
    """Return the product of all arguments."""
    out: Poly = (Fraction(1),)
    for q in ps:
        if not out or not q:
            return ()
        r = [Fraction(0)] * (len(out) + len(q) - 1)
        for i, a in enumerate(out):
            if a:
                for j, b in enumerate(q):
                    r[i + j] += a * b
        out = trim(r)
    return out


def reflect(p: Poly) -> Poly:
    """Return p(-s)."""
    return tuple(a if i % 2 == 0 else -a for i, a in enumerate(p))


def deriv(p: Poly) -> Poly:
    """Return dp/dx."""
    return trim(tuple(i * p[i] for i in range(1, len(p))))


def divmod_poly(p: Poly, q: Poly) -> tuple[Poly, Poly]:
    """Exact polynomial division p = quot * q + rem."""
    if not q:
        raise ZeroDivisionError("polynomial division by zero")
    rem = list(p)
    dq = len(q) - 1
    quot = [Fraction(0)] * max(len(p) - dq, 0)
    lead = q[-1]
    for k in range(len(p) - 1 - dq, -1, -1):
        c = rem[k + dq] / lead
        quot[k] = c
        if c:
            for j in range(dq + 1):
                rem[k + j] -= c * q[j]
    return trim(quot), trim(rem[:dq])


def monic(p: Poly) -> Poly:
    """Scale p to leading coefficient 1 (zero stays zero)."""
    return scale(p, 1 / p[-1]) if p else p


def gcd(p: Poly, q: Poly) -> Poly:
    """Monic greatest common divisor (Euclid over the rationals)."""
    a, b = monic(p), monic(q)
    while b:
        a, b = b, monic(divmod_poly(a, b)[1])
    return a


def evaluate(p: Poly, x: Fraction) -> Fraction:
    """Exact Horner evaluation of p at a rational x."""
    acc = Fraction(0)
    for a in reversed(p):
        acc = acc * x + a
    return acc


def even_part_in_x(p: Poly) -> Poly:
    """For p(s), return q(x) with q(w^2) = Re p(jw) (the even part, s^2 = -x)."""
    return trim(tuple(p[2 * k] * (-1 if k % 2 else 1) for k in range((len(p) + 1) // 2)))


def strip_x(p: Poly) -> tuple[Poly, int]:
    """Split p = x^m q with q(0) != 0; return (q, m)."""
    m = 0
    while m < len(p) and p[m] == 0:
        m += 1
    return tuple(p[m:]), m


def is_hurwitz(p: Poly) -> bool:
    """Exact Routh test: True iff all roots of p lie in the open left half-plane."""
    if not p:
        return False
    c = [a if p[-1] > 0 else -a for a in reversed(p)]  # descending, leading > 0
    if len(c) == 1:
        return True
    rows = [c[0::2], c[1::2]]
    while len(rows[-1]) and len(rows) < len(c):
        r0, r1 = rows[-2], rows[-1]
        if r1[0] <= 0 or r0[0] <= 0:
            return False
        nxt = [(r1[0] * (r0[k + 1] if k + 1 < len(r0) else 0)
                - r0[0] * (r1[k + 1] if k + 1 < len(r1) else 0)) / r1[0]
               for k in range(len(r0) - 1)]
        rows.append(nxt)
    return len(rows) == len(c) and all(r and r[0] > 0 for r in rows)


def odd_multiplicity_part(p: Poly) -> Poly:
    """Monic square-free product of the factors of p with odd multiplicity (Yun)."""
    if degree(p) < 1:
        return (Fraction(1),)
    a = gcd(p, deriv(p))
    b = divmod_poly(p, a)[0]
    c = divmod_poly(deriv(p), a)[0]
    d = sub(c, deriv(b))
    out: Poly = (Fraction(1),)
    i = 1
    while degree(b) > 0:
        ai = gcd(b, d)
        if i % 2 == 1:
            out = mul(out, ai)
        b = divmod_poly(b, ai)[0]
        c = divmod_poly(d, ai)[0]
        d = sub(c, deriv(b))
        i += 1
    return monic(out)


def sturm_sequence(p: Poly) -> list[Poly]:
    """Sturm sequence p, p', -rem(...), ... (p assumed square-free)."""
    seq = [p, deriv(p)]
    while degree(seq[-1]) > 0:
        r = divmod_poly(seq[-2], seq[-1])[1]
        if not r:
            break
        seq.append(scale(r, -1))
    return seq


def _sign_changes(vals: Iterable[Fraction]) -> int:
    signs = [v > 0 for v in vals if v != 0]
    return sum(1 for s0, s1 in zip(signs, signs[1:]) if s0 != s1)


def count_roots(seq: list[Poly], lo: Fraction, hi: Fraction | None) -> int:
    """Distinct real roots in (lo, hi]; hi=None means +infinity."""
    v_lo = _sign_changes(evaluate(q, lo) for q in seq)
    if hi is None:
        v_hi = _sign_changes(q[-1] for q in seq if q)
    else:
        v_hi = _sign_changes(evaluate(q, hi) for q in seq)
    return v_lo - v_hi


def _geo_mid(lo: Fraction, hi: Fraction) -> Fraction:
    m = Fraction(float(np.sqrt(float(lo) * float(hi))))
    return m if lo < m < hi else (lo + hi) / 2


def positive_roots(p: Poly, rel_tol: float = 1e-14) -> list[float]:
    """All distinct roots of square-free p in (0, inf), isolated exactly by Sturm.

    Args:
        p: square-free polynomial with p(0) != 0.
        rel_tol: relative width at which bisection stops.
    Returns:
        Sorted root values (float), each exact to about rel_tol.
    """
    if degree(p) < 1:
        return []
    seq = sturm_sequence(p)
    mags = [abs(a) for a in p]
    hi = 1 + max(mags[:-1]) / mags[-1]            # Cauchy bound on |roots|
    lo = 1 / (1 + max(mags[1:]) / mags[0])        # lower bound on |roots|
    lo, hi = Fraction(lo) / 2, Fraction(hi) * 2
    stack = [(lo, hi, count_roots(seq, lo, hi))]
    isolated: list[tuple[Fraction, Fraction]] = []
    while stack:
        a, b, n = stack.pop()
        if n == 0:
            continue
        if n == 1:
            isolated.append((a, b))
            continue
        m = _geo_mid(a, b)
        n_left = count_roots(seq, a, m)
        stack += [(a, m, n_left), (m, b, n - n_left)]
    roots = []
    for a, b in isolated:
        fb = evaluate(p, b)
        while fb != 0 and float(b - a) > rel_tol * float(b):
            m = _geo_mid(a, b)
            fm = evaluate(p, m)
            if fm == 0:
                a = b = m
                break
            if (fm > 0) == (fb > 0):
                b, fb = m, fm
            else:
                a = m
        if fb == 0:
            a = b
        roots.append(float((a + b) / 2))
    return sorted(roots)


def to_float(p: Poly) -> np.ndarray:
    """Ascending float coefficients (for vectorized evaluation)."""
    return np.array([float(a) for a in p], dtype=float) if p else np.zeros(1)
