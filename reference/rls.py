"""Recursive least squares identification of the dynamic model (eqs. 10-15).

Difference equation (10), with the operating-point factor folded into the input:
    f(k) = -a1 f(k-1) - a2 f(k-2) + b1 x(k-1-nd) + b2 x(k-2-nd),
    x = v^alpha w^beta d^gamma  (the caller scales x; u = d^gamma is eq. 9).
Because x already carries v^alpha w^beta, the identified b1, b2 exclude the
operating-point factor, as in eq. 8 and ``fswgen.reference.model.DynamicModel``.

RLS (11)-(15): phi(k) = [-f(k-1), -f(k-2), x(k-1-nd), x(k-2-nd)]^T,
q(k) = P phi / (1 + phi^T P phi), eta += q (y(k) - phi^T eta),
P = (I - q phi^T) P, eta(0) = ones, P(0) = 100 I, and P is reset to P(0)
whenever any diagonal entry of P falls below 10% of its initial value.

Conditioning: with absolute regressors (f ~ 3 kN, x ~ 50) the prior 1/P0 =
0.01 outweighs the data in all but the steady-state direction, so P0 = 100
finds the DC gain but not a1, a2 (P0 = 1e8 does); see tests/reference/test_rls.py.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

import numpy as np

from fswgen.reference.model import DynamicModel


@dataclass(frozen=True)
class RLSResult:
    """Final RLS estimate eta = [a1 a2 b1 b2] (eq. 12) and its history.

    ``eta_history`` has one row per update (``samples_used`` rows, the row
    for sample k holding eta(k)); ``resets`` counts covariance resets.
    """

    a1: float
    a2: float
    b1: float
    b2: float
    eta_history: np.ndarray
    resets: int
    samples_used: int

    @property
    def eta(self) -> tuple[float, float, float, float]:
        return (self.a1, self.a2, self.b1, self.b2)

    def to_model(self, nd: int, T_s: float = 0.1) -> DynamicModel:
        """DynamicModel (eq. 8) with these coefficients, delay nd, period T_s."""
        return DynamicModel(a1=self.a1, a2=self.a2, b1=self.b1, b2=self.b2, nd=int(nd), T_s=float(T_s))


def rls_identify(f, x, nd: int = 5, y=None, P0: float = 100.0, reset_fraction: float = 0.1,
                 eta0=(1.0, 1.0, 1.0, 1.0), start: int = 0) -> RLSResult:
    """Identify [a1 a2 b1 b2] of eq. 10 by the RLS of eqs. 11-15.

    f: force used in the regressor (eq. 11: the filtered force); x: scaled
    input v^alpha w^beta d^gamma; y: regression target (default f);
    nd: delay in samples; P0: P(0) = P0 I; reset_fraction: reset P to P(0)
    when any diagonal of P drops below reset_fraction * P0; start: first
    sample index allowed (skips the initial transient). Updates run for
    k = max(start, nd + 2) .. len(f) - 1.
    """
    f = np.asarray(f, dtype=float).ravel()
    x = np.asarray(x, dtype=float).ravel()
    yt = f if y is None else np.asarray(y, dtype=float).ravel()
    n = f.size
    if x.size != n or yt.size != n:
        raise ValueError(f"f, x and y must have the same length (got {n}, {x.size}, {yt.size})")
    nd = int(nd)
    if nd < 0:
        raise ValueError(f"nd must be >= 0, got {nd}")
    if not (P0 > 0.0):
        raise ValueError(f"P0 must be > 0, got {P0}")
    if not (0.0 <= reset_fraction < 1.0):
        raise ValueError(f"reset_fraction must be in [0, 1), got {reset_fraction}")
    eta = np.array(eta0, dtype=float).ravel()
    if eta.size != 4:
        raise ValueError(f"eta0 must have 4 entries [a1 a2 b1 b2], got {eta.size}")
    k0 = max(int(start), nd + 2)
    if k0 >= n:
        raise ValueError(f"no samples to identify from: need len(f) > max(start, nd + 2) = {k0}, got {n}")

    P_init = P0 * np.eye(4)
    threshold = reset_fraction * P0
    P = P_init.copy()
    identity = np.eye(4)
    hist = np.empty((n - k0, 4))
    resets = 0
    for i, k in enumerate(range(k0, n)):
        phi = np.array([-f[k - 1], -f[k - 2], x[k - 1 - nd], x[k - 2 - nd]])
        Pphi = P @ phi
        q = Pphi / (1.0 + phi @ Pphi)                      # eq. 13
        eta = eta + q * (yt[k] - phi @ eta)                # eq. 14
        P = (identity - np.outer(q, phi)) @ P              # eq. 15
        if np.any(np.diag(P) < threshold):                 # covariance reset
            P = P_init.copy()
            resets += 1
        hist[i] = eta
    return RLSResult(a1=float(eta[0]), a2=float(eta[1]), b1=float(eta[2]), b2=float(eta[3]),
                     eta_history=hist, resets=resets, samples_used=n - k0)


def average_models(results_or_tuples: Iterable) -> tuple[float, float, float, float]:
    """Plain arithmetic mean of [a1 a2 b1 b2] over runs (Table 2 "avg" row)."""
    rows = []
    for r in results_or_tuples:
        if isinstance(r, RLSResult):
            rows.append(r.eta)
        elif isinstance(r, DynamicModel):
            rows.append((r.a1, r.a2, r.b1, r.b2))
        else:
            t = tuple(float(c) for c in r)
            if len(t) != 4:
                raise ValueError(f"expected (a1, a2, b1, b2), got {len(t)} values")
            rows.append(t)
    if not rows:
        raise ValueError("no models to average")
    m = np.mean(np.array(rows, dtype=float), axis=0)
    return (float(m[0]), float(m[1]), float(m[2]), float(m[3]))
