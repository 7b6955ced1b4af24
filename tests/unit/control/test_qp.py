"""harness.control.qp: the problem assembly behind solve_qp, and solve_qp against an independent solver."""

import clarabel
import numpy as np
import pytest
import scipy.sparse as sp
from scipy.optimize import lsq_linear

from harness.control import qp


def _reference_assembly(P, q, s, A_eq, b_eq, A_in, b_in, lb, ub):
    """The assembly written with scipy.sparse products (the original solve_qp code)."""
    n = q.size
    D = sp.diags(s)
    Ps = qp.upper_triangular_csc(D @ sp.csc_matrix(P) @ D)
    blocks, rhs, cones = [], [], []
    if A_eq is not None:
        Ae = sp.csc_matrix(A_eq) @ D
        blocks.append(Ae)
        rhs.append(np.asarray(b_eq, dtype=float).ravel())
        cones.append(("zero", Ae.shape[0]))
    ineq, ineq_rhs = [], []
    if A_in is not None:
        ineq.append(sp.csc_matrix(A_in) @ D)
        ineq_rhs.append(np.asarray(b_in, dtype=float).ravel())
    for bound, sign in ((ub, 1.0), (lb, -1.0)):
        if bound is None:
            continue
        bound = np.asarray(bound, dtype=float).ravel()
        idx = np.flatnonzero(np.isfinite(bound))
        if idx.size:
            ineq.append(sp.csc_matrix((sign * np.ones(idx.size), (np.arange(idx.size), idx)), shape=(idx.size, n)))
            ineq_rhs.append((bound[idx] if sign > 0 else -bound[idx]) / s[idx])
    if ineq:
        Ai = sp.vstack(ineq, format="csc")
        blocks.append(Ai)
        rhs.append(np.concatenate(ineq_rhs))
        cones.append(("nonneg", Ai.shape[0]))
    if not blocks:
        return Ps, q * s, sp.csc_matrix((0, n)), np.zeros(0), cones
    return Ps, q * s, sp.vstack(blocks, format="csc"), np.concatenate(rhs), cones


def _same_csc(a, b):
    a, b = sp.csc_matrix(a), sp.csc_matrix(b)
    a.sort_indices()
    b.sort_indices()
    return (a.shape == b.shape and np.array_equal(a.indptr, b.indptr) and np.array_equal(a.indices, b.indices)
            and np.array_equal(a.data, b.data))


def _cone_list(cones):
    return [("zero" if isinstance(c, clarabel.ZeroConeT) else "nonneg", c.dim) for c in cones]


def _problems():
    rng = np.random.default_rng(11)
    for trial in range(40):
        n = int(rng.integers(2, 40))
        B = rng.normal(size=(n + 3, n)) * (rng.random((n + 3, n)) < 0.3)
        P = B.T @ B + 1e-3 * np.eye(n)
        q = rng.normal(size=n)
        s = rng.uniform(1e-4, 10.0, n)
        A_eq = b_eq = A_in = b_in = lb = ub = None
        if trial % 2:
            A_eq = rng.normal(size=(2, n)) * (rng.random((2, n)) < 0.5)
            b_eq = rng.normal(size=2)
        if trial % 3:
            A_in = sp.random(3, n, density=0.4, random_state=trial, format="csc")
            b_in = rng.normal(size=3) + 5.0
        if trial % 5 != 1:
            lb = np.where(rng.random(n) < 0.2, -np.inf, -rng.uniform(0.1, 2.0, n))
            ub = np.where(rng.random(n) < 0.2, np.inf, rng.uniform(0.1, 2.0, n))
        yield (sp.csc_matrix(P) if trial % 4 else P), q, s, A_eq, b_eq, A_in, b_in, lb, ub


def test_assembly_is_bit_identical_to_scipy_products():
    for args in _problems():
        Ps, qs, A, b, cones = qp.assemble(*args)
        Rs, rq, RA, rb, rc = _reference_assembly(*args)
        assert _same_csc(Ps, Rs) and _same_csc(A, RA)
        assert np.array_equal(qs, rq) and np.array_equal(b, rb)
        assert _cone_list(cones) == rc


def test_mpc_problems_assemble_identically():
    """The MPC's own problems (soft and hard terminal rows) through both assemblies."""
    from harness.control.mpc import MPCSettings
    from harness.config import ModelParams
    from harness.control.mpc import MPC

    p = ModelParams(t_f=8.1, C_v_to_v=1.45, C_v_to_q=13.7, C_theta_to_v=1.74, theta_0=0.037,
                    C_theta_to_q=-16.8, C_q_to_q=-3.94, C_de_to_q=-9.26, delta_0=0.0246, C_w=719.0)
    seen = []
    real = qp.assemble

    def spy(*args):
        seen.append(args)
        return real(*args)

    qp_assemble = pytest.MonkeyPatch()
    qp_assemble.setattr(qp, "assemble", spy)
    try:
        for terminal in ("soft", "hard"):
            m = MPC(MPCSettings(terminal=terminal), 0.02, 12.0)
            for k in (150, 260, 380):
                m.step(k, p, (0.001, 0.0012), (0.02, 0.021), 0.01)
    finally:
        qp_assemble.undo()
    assert len(seen) == 6
    for args in seen:
        Ps, qs, A, b, cones = qp.assemble(*args)
        Rs, rq, RA, rb, rc = _reference_assembly(*args)
        assert _same_csc(Ps, Rs) and _same_csc(A, RA)
        assert np.array_equal(qs, rq) and np.array_equal(b, rb) and _cone_list(cones) == rc


def test_solve_qp_box_least_squares_matches_lsq_linear():
    rng = np.random.default_rng(3)
    for _ in range(10):
        C = rng.normal(size=(30, 12))
        r = rng.normal(size=30) * 3
        lo, hi = -rng.uniform(0, 1, 12), rng.uniform(0, 1, 12)
        res = qp.least_squares_qp(C, r, lb=lo, ub=hi, scale=hi - lo)
        ref = lsq_linear(C, r, bounds=(lo, hi), method="bvls", tol=1e-14)
        assert res.ok
        f, f_ref = np.sum((C @ res.x - r) ** 2), np.sum((C @ ref.x - r) ** 2)
        assert abs(f - f_ref) <= 1e-7 * f_ref


def test_mismatched_shapes_are_refused_not_merged():
    P, q = np.eye(3), np.ones(3)
    bad = [dict(A_eq=np.ones((3, 3)), b_eq=np.ones(2)),        # a row without a right-hand side
           dict(A_eq=np.ones((1, 2)), b_eq=np.ones(1)),        # too few columns
           dict(A_in=np.ones((2, 3)), b_in=None),
           dict(lb=np.zeros(2))]
    for kw in bad:
        res = qp.solve_qp(P, q, **kw)
        assert not res.ok and res.x is None and res.status.startswith("InvalidInput"), kw


def test_stored_zeros_are_dropped_like_the_sparse_products():
    P = sp.csc_matrix(np.diag([2.0, 3.0, 4.0]))
    P.data[1] = 0.0                                            # a stored zero
    Ps, *_ = qp.assemble(P, np.ones(3), np.ones(3), None, None, None, None, None, None)
    assert Ps.nnz == 2 and P.nnz == 3                          # the caller's matrix untouched
