"""Independent reference computations for the passivity tests (no exact_poly use)."""
from __future__ import annotations

import numpy as np


def loop_solve_z(w, k, ja, pi, ii, po, io, do=0.0, t=0.0, td=0.0, v=0.0, p=0.0, je=0.0):
    """Z(jw) by solving the loop equations (2.3)+(2.5)-(2.7) as a linear system.

    Unknowns [phi_A, tau_A, tau_L, w_ref, w_est] for phi_L = 1, tau_ref = -P phi_L.
    """
    s = 1j * np.atleast_1d(np.asarray(w, dtype=float))
    gi = pi + ii / s
    go = po + io / s + do * s / (t * s + 1)
    n = s.size
    m = np.zeros((n, 5, 5), complex)
    b = np.zeros((n, 5), complex)
    m[:, 0, 0], m[:, 0, 2], b[:, 0] = -k, 1, -k                     # tau_L = K(phi_A - phi_L)
    m[:, 1, 0], m[:, 1, 1], m[:, 1, 2] = ja * s**2 + v * s, -1, 1   # plant (2.3)
    m[:, 2, 4], m[:, 2, 0] = td * s + 1, -s                          # filtered velocity (2.7)
    m[:, 3, 3], m[:, 3, 2], b[:, 3] = 1, go, -go * p                 # (2.6)
    m[:, 4, 1], m[:, 4, 3], m[:, 4, 4] = 1, -gi, gi                  # (2.7)
    x = np.linalg.solve(m, b[..., None])[..., 0]
    return x[:, 2] / (-1.0 * s) + je * s


def state_matrix(k, ja, pi, ii, po, io, do=0.0, t=0.0, td=0.0, v=0.0):
    """Closed-loop A matrix (phi_L = 0) written directly from the block diagram."""
    # state: phi_A, w_A, [w_est], [xi_o], [eta], [xi_i]; states only where gains are > 0
    idx = {"pa": 0, "wa": 1}
    for name, on in (("we", td > 0), ("xo", io > 0), ("eta", do > 0 and t > 0), ("xi", ii > 0)):
        if on:
            idx[name] = len(idx)
    n = len(idx)
    e = np.zeros(n)
    e[0] = -k                                                     # e = -K phi_A
    edot = np.zeros(n)
    edot[1] = -k                                                  # de/dt = -K w_A
    wref = po * e
    if "xo" in idx:
        wref[idx["xo"]] += io
    if "eta" in idx:
        wref = wref + do / t * e
        wref[idx["eta"]] -= do / t
    elif t == 0:
        wref = wref + do * edot
    west = np.zeros(n)
    west[idx["we"] if "we" in idx else 1] = 1
    u = wref - west
    taua = pi * u
    if "xi" in idx:
        taua[idx["xi"]] += ii
    a = np.zeros((n, n))
    a[0, 1] = 1
    a[1] = taua / ja
    a[1, 0] -= k / ja
    a[1, 1] -= v / ja
    if "we" in idx:
        a[idx["we"], 1] += 1 / td
        a[idx["we"], idx["we"]] -= 1 / td
    if "xo" in idx:
        a[idx["xo"]] = e
    if "eta" in idx:
        a[idx["eta"]] = e / t
        a[idx["eta"], idx["eta"]] -= 1 / t
    if "xi" in idx:
        a[idx["xi"]] = u
    return a
