"""Shared quadratic-programming plumbing on top of Clarabel.

Used by the estimator's Y-step and by the MPC, so that the conversions
(upper-triangular CSC, cones), the status handling, the finiteness checks and
the variable scaling live in one place.

Problem solved::

    minimize    0.5 x' P x + q' x
    subject to  A_eq x  = b_eq
                A_in x <= b_in
                lb <= x <= ub

Variable scaling: with ``scale`` = s > 0 the solver sees ``x = s * xs``, so a
variable whose natural range is ``s`` becomes a variable of range about 1.
Radians and pixels differ by about 1e5; scaling each variable by its
interval width keeps the KKT system well conditioned.

Clarabel checks dimensions only: a NaN in ``b`` is reported as dual
infeasible and a non-convex ``P`` may be reported solved, so inputs are
checked finite here before any call, and only ``Solved`` / ``AlmostSolved``
results carry an ``x``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import clarabel
import numpy as np
import scipy.sparse as sp

#: statuses whose x is usable
OK_STATUSES = ("Solved", "AlmostSolved")


@dataclass(frozen=True)
class QPResult:
    """Outcome of one QP solve.

    ``x`` is None unless ``ok``: a failed solve never hands out a point.
    """

    x: np.ndarray | None
    status: str
    ok: bool
    objective: float
    iterations: int
    solve_time_s: float


def upper_triangular_csc(P) -> sp.csc_matrix:
    """Upper triangle of a symmetric matrix as CSC, the form Clarabel wants."""
    P = sp.csc_matrix(P)
    return sp.triu(P, format="csc")


def default_settings(**overrides) -> clarabel.DefaultSettings:
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    for key, value in overrides.items():
        setattr(settings, key, value)
    return settings


def _finite(name, arr):
    if arr is None:
        return None
    data = arr.data if sp.issparse(arr) else np.asarray(arr, dtype=float)
    if not np.all(np.isfinite(data)):
        bad = int(np.size(data) - np.count_nonzero(np.isfinite(data)))
        return f"{name} has {bad} non-finite entries"
    return None


def _failure(status: str) -> QPResult:
    return QPResult(None, status, False, float("nan"), 0, 0.0)


def solve_qp(
    P,
    q,
    *,
    A_eq=None,
    b_eq=None,
    A_in=None,
    b_in=None,
    lb=None,
    ub=None,
    scale=None,
    settings: clarabel.DefaultSettings | None = None,
) -> QPResult:
    """Solve a convex QP with Clarabel; see the module docstring.

    Parameters
    ----------
    P : (n, n) array or sparse, symmetric positive semidefinite
    q : (n,) array
    A_eq, b_eq : equality rows (optional)
    A_in, b_in : inequality rows ``A_in x <= b_in`` (optional)
    lb, ub : (n,) bounds (optional; use +-inf entries for no bound)
    scale : (n,) positive variable scaling (optional)

    Returns
    -------
    QPResult
        ``x`` in the original (unscaled) variables when ``ok``.
    """
    q = np.asarray(q, dtype=float).ravel()
    n = q.size
    for name, arr in (("P", P), ("q", q), ("A_eq", A_eq), ("b_eq", b_eq),
                      ("A_in", A_in), ("b_in", b_in)):
        problem = _finite(name, arr)
        if problem:
            return _failure(f"NonFiniteInput: {problem}")
    for name, arr in (("lb", lb), ("ub", ub)):
        if arr is not None and np.any(np.isnan(np.asarray(arr, dtype=float))):
            return _failure(f"NonFiniteInput: {name} has NaN entries")
    for name, A, b in (("A_eq", A_eq, b_eq), ("A_in", A_in, b_in)):
        if A is not None:
            shape, rows = tuple(np.shape(A)), int(np.size(b)) if b is not None else -1
            if shape != (rows, n):
                return _failure(f"InvalidInput: {name} has shape {shape}, expected ({rows}, {n}) "
                                f"from its right-hand side and q")
    for name, arr in (("lb", lb), ("ub", ub)):
        if arr is not None and np.size(arr) != n:
            return _failure(f"InvalidInput: {name} has {np.size(arr)} entries, expected {n}")
    if scale is None:
        s = np.ones(n)
    else:
        s = np.asarray(scale, dtype=float).ravel()
        if s.size != n or not np.all(np.isfinite(s)) or np.any(s <= 0):
            return _failure("NonFiniteInput: scale must be finite and positive")
    Ps, qs, A, b, cones = assemble(P, q, s, A_eq, b_eq, A_in, b_in, lb, ub)

    t0 = time.perf_counter()
    solver = clarabel.DefaultSolver(Ps, qs, A, b, cones, settings or default_settings())
    sol = solver.solve()
    elapsed = time.perf_counter() - t0
    status = str(sol.status).split(".")[-1]
    x = np.asarray(sol.x, dtype=float) * s
    ok = status in OK_STATUSES and x.size == n and bool(np.all(np.isfinite(x)))
    if status in OK_STATUSES and not ok:
        status = "NonFiniteSolution"
    return QPResult(
        x if ok else None,
        status,
        ok,
        float(sol.obj_val) if ok else float("nan"),
        int(sol.iterations),
        elapsed,
    )


def _triplets(M):
    """``(rows, cols, data)`` of a matrix in canonical CSC order, without zeros (stored or not)."""
    M = sp.csc_matrix(M)
    if not M.has_canonical_format or (M.nnz and not np.all(M.data)):
        M = M.copy()                     # never the caller's matrix
        M.sum_duplicates()
        M.eliminate_zeros()
    cols = np.repeat(np.arange(M.shape[1]), np.diff(M.indptr))
    return M.indices, cols, M.data


def assemble(P, q, s, A_eq, b_eq, A_in, b_in, lb, ub):
    """Clarabel's data for :func:`solve_qp` in the scaled variables ``x = s * xs``.

    ``P_s = triu(D P D)``, ``A_s = A D`` (D = diag(s)) with the rows ``[A_eq;
    A_in; I_ub; -I_lb]`` (finite bounds only, right-hand sides divided by s),
    cones ``[Zero, Nonnegative]``. Built from index triplets with numpy in one
    CSC conversion each; for matrices without duplicate entries (all the
    harness builds) entry by entry the same floating-point products as
    ``D @ P @ D`` in scipy.sparse (tests/unit/control/test_qp.py compares them bit for bit).
    """
    n = q.size
    r, c, v = _triplets(P)
    keep = r <= c
    Ps = sp.csc_matrix((((s[r] * v) * s[c])[keep], (r[keep], c[keep])), shape=(n, n))
    qs = q * s
    rows, cols, vals, rhs, cones = [], [], [], [], []
    m = 0

    def add(r, c, v, b):
        nonlocal m
        rows.append(r + m)
        cols.append(c)
        vals.append(v)
        rhs.append(b)
        m += b.size

    if A_eq is not None:
        r, c, v = _triplets(A_eq)
        b = np.asarray(b_eq, dtype=float).ravel()
        add(r, c, v * s[c], b)
        cones.append(clarabel.ZeroConeT(b.size))
    m_in = m
    if A_in is not None:
        r, c, v = _triplets(A_in)
        add(r, c, v * s[c], np.asarray(b_in, dtype=float).ravel())
    for bound, sign in ((ub, 1.0), (lb, -1.0)):
        if bound is None:
            continue
        bound = np.asarray(bound, dtype=float).ravel()
        idx = np.flatnonzero(np.isfinite(bound))
        if idx.size:
            add(np.arange(idx.size), idx, np.full(idx.size, sign), sign * bound[idx] / s[idx])
    if m > m_in:
        cones.append(clarabel.NonnegativeConeT(m - m_in))
    if rows:
        A = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(m, n))
        b = np.concatenate(rhs)
    else:
        A = sp.csc_matrix((0, n))
        b = np.zeros(0)
    return Ps, qs, A, b, cones


def least_squares_qp(M, r, **kwargs) -> QPResult:
    """Minimize ``||M x - r||^2`` under the constraints of :func:`solve_qp`.

    ``P = 2 M'M`` and ``q = -2 M'r``; the constant ``||r||^2`` is dropped
    from the reported objective.
    """
    M = sp.csc_matrix(M) if sp.issparse(M) else np.asarray(M, dtype=float)
    r = np.asarray(r, dtype=float).ravel()
    P = 2.0 * (M.T @ M)
    q = -2.0 * (M.T @ r)
    return solve_qp(P, np.asarray(q).ravel(), **kwargs)


class ReusableQP:
    """A Clarabel solver kept across solves of problems with one fixed structure.

    The problem is :func:`solve_qp`'s with ``P`` given by the values ``P_data``
    on a fixed upper-triangular CSC pattern (``P_indptr``, ``P_indices``;
    explicit zeros are kept as structural entries), a fixed constraint matrix
    ``A`` and cones, and only ``P_data``, ``q`` and ``b`` changing between
    solves. The first solve sets Clarabel up (symbolic factorization of the
    KKT pattern, equilibration); later solves overwrite the data in place
    with ``DefaultSolver.update`` (which needs presolve off and structural
    zeros kept, so both are forced off). Clarabel keeps the equilibration of
    the first problem, so the caller should keep the data of comparable scale
    from solve to solve (e.g. variables scaled to O(1) ranges). A failed
    solve discards the solver, so the next one starts from scratch.

    The variables are the solver's (no scaling is applied here).
    """

    def __init__(self, P_indptr, P_indices, A, cones, settings: clarabel.DefaultSettings | None = None):
        self.n = int(len(P_indptr) - 1)
        self._indptr = np.asarray(P_indptr, dtype=np.int64)
        self._indices = np.asarray(P_indices, dtype=np.int64)
        self.nnz = int(self._indptr[-1])
        self._A = sp.csc_matrix(A)
        if self._A.shape[1] != self.n:
            raise ValueError("A and P have different numbers of columns")
        self._cones = list(cones)
        settings = settings or default_settings()
        settings.presolve_enable = False
        settings.input_sparse_dropzeros = False
        self._settings = settings
        self._solver = None
        #: solver set-ups so far (the first solve and any after a failure)
        self.setups = 0

    def solve(self, P_data, q, b) -> QPResult:
        P_data = np.asarray(P_data, dtype=float).ravel()
        q = np.asarray(q, dtype=float).ravel()
        b = np.asarray(b, dtype=float).ravel()
        if P_data.size != self.nnz or q.size != self.n or b.size != self._A.shape[0]:
            return _failure("NonFiniteInput: wrong data sizes for this structure")
        for name, arr in (("P", P_data), ("q", q), ("b", b)):
            problem = _finite(name, arr)
            if problem:
                return _failure(f"NonFiniteInput: {problem}")
        t0 = time.perf_counter()
        if self._solver is None:
            P = sp.csc_matrix((P_data, self._indices, self._indptr), shape=(self.n, self.n))
            self._solver = clarabel.DefaultSolver(P, q, self._A, b, self._cones, self._settings)
            self.setups += 1
        else:
            self._solver.update(P=P_data, q=q, b=b)
        sol = self._solver.solve()
        elapsed = time.perf_counter() - t0
        status = str(sol.status).split(".")[-1]
        x = np.asarray(sol.x, dtype=float)
        ok = status in OK_STATUSES and x.size == self.n and bool(np.all(np.isfinite(x)))
        if status in OK_STATUSES and not ok:
            status = "NonFiniteSolution"
        if not ok:
            self._solver = None
        return QPResult(x if ok else None, status, ok,
                        float(sol.obj_val) if ok else float("nan"), int(sol.iterations), elapsed)
