"""harness.control.qp refuses non-finite input before Clarabel sees it.

Clarabel checks dimensions only: a NaN in ``b`` comes back as "dual
infeasible", a NaN in ``P`` may come back "Solved". ``solve_qp`` and
``ReusableQP.solve`` must return a failure naming the input, never call the
solver, and never hand out an ``x``; infinite bounds mean "no bound".
"""

from __future__ import annotations

import clarabel
import numpy as np
import pytest
import scipy.sparse as sp

from harness.control import qp

N = 4


def _problem():
    P = sp.csc_matrix(np.diag([2.0, 3.0, 4.0, 5.0]))
    q = np.array([-1.0, 1.0, -2.0, 0.5])
    A_eq = sp.csc_matrix(np.ones((1, N)))
    b_eq = np.array([0.3])
    A_in = sp.csc_matrix(np.eye(N)[:2])
    b_in = np.array([1.0, 1.0])
    return dict(P=P, q=q, A_eq=A_eq, b_eq=b_eq, A_in=A_in, b_in=b_in, lb=-np.ones(N), ub=np.ones(N))


@pytest.fixture
def no_solver(monkeypatch):
    """Clarabel must not be reached: its solver raises if constructed."""
    def refuse(*a, **k):
        raise AssertionError("Clarabel was called with non-finite input")

    monkeypatch.setattr(qp.clarabel, "DefaultSolver", refuse)


def _spoil(kw, name, value):
    kw = dict(kw)
    if name == "P":
        P = kw["P"].toarray()
        P[1, 1] = value
        kw["P"] = sp.csc_matrix(P)
    elif name in ("A_eq", "A_in"):
        A = kw[name].toarray()
        A[0, 0] = value
        kw[name] = sp.csc_matrix(A)
    else:
        arr = np.array(kw[name], dtype=float)
        arr[0] = value
        kw[name] = arr
    return kw


def test_the_clean_problem_solves():
    res = qp.solve_qp(**_problem())
    assert res.ok and res.status in qp.OK_STATUSES and res.x.shape == (N,)
    assert res.x.sum() == pytest.approx(0.3, abs=1e-7)


@pytest.mark.parametrize("name", ["P", "q", "A_eq", "b_eq", "A_in", "b_in"])
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite_data_is_refused_before_the_solver(no_solver, name, value):
    res = qp.solve_qp(**_spoil(_problem(), name, value))
    assert not res.ok and res.x is None
    assert res.status == f"NonFiniteInput: {name} has 1 non-finite entries", res.status
    assert np.isnan(res.objective) and res.iterations == 0 and res.solve_time_s == 0.0


@pytest.mark.parametrize("name", ["lb", "ub"])
def test_nan_bounds_are_refused(no_solver, name):
    res = qp.solve_qp(**_spoil(_problem(), name, np.nan))
    assert not res.ok and res.x is None and res.status == f"NonFiniteInput: {name} has NaN entries"


def test_infinite_bounds_mean_no_bound():
    kw = _problem()
    kw["lb"] = np.full(N, -np.inf)
    kw["ub"] = np.array([np.inf, np.inf, np.inf, 1.0])
    res = qp.solve_qp(**kw)
    assert res.ok and np.all(np.isfinite(res.x))


@pytest.mark.parametrize("scale", [np.array([1.0, 0.0, 1.0, 1.0]), np.array([1.0, -2.0, 1.0, 1.0]),
                                   np.array([1.0, np.nan, 1.0, 1.0]), np.array([1.0, np.inf, 1.0, 1.0]),
                                   np.ones(N + 1)])
def test_bad_scale_is_refused(no_solver, scale):
    res = qp.solve_qp(**_problem(), scale=scale)
    assert not res.ok and res.status == "NonFiniteInput: scale must be finite and positive"


def test_count_of_bad_entries_is_reported(no_solver):
    q = np.array([np.nan, 1.0, np.inf, 0.0])
    res = qp.solve_qp(_problem()["P"], q)
    assert res.status == "NonFiniteInput: q has 2 non-finite entries"


def test_non_finite_solution_is_not_handed_out(monkeypatch):
    class Sol:
        status = "SolverStatus.Solved"
        x = [0.0, np.nan, 0.0, 0.0]
        obj_val = 0.0
        iterations = 3

    class Fake:
        def __init__(self, *a):
            pass

        def solve(self):
            return Sol()

    monkeypatch.setattr(qp.clarabel, "DefaultSolver", Fake)
    res = qp.solve_qp(**_problem())
    assert not res.ok and res.x is None and res.status == "NonFiniteSolution"


def _reusable():
    n = 3
    indptr, indices = np.array([0, 1, 2, 3]), np.array([0, 1, 2])
    A = sp.vstack([sp.identity(n), -sp.identity(n)], format="csc")
    return qp.ReusableQP(indptr, indices, A, [clarabel.NonnegativeConeT(2 * n)])


def test_reusable_qp_refuses_non_finite_data_and_recovers():
    R = _reusable()
    good = (np.array([2.0, 2.0, 2.0]), np.array([-1.0, 0.0, 1.0]), np.ones(6))
    res = R.solve(*good)
    assert res.ok and res.x == pytest.approx([0.5, 0.0, -0.5], abs=1e-7)
    for i, name in enumerate(("P", "q", "b")):
        bad = [a.copy() for a in good]
        bad[i][0] = np.nan
        out = R.solve(*bad)
        assert not out.ok and out.x is None and out.status == f"NonFiniteInput: {name} has 1 non-finite entries"
    bad_b = good[2].copy()
    bad_b[3] = np.inf
    assert R.solve(good[0], good[1], bad_b).status.startswith("NonFiniteInput: b")
    assert R.setups == 1                       # refused before the solver: it was kept
    assert R.solve(*good).ok and R.setups == 1


def test_reusable_qp_refuses_wrong_sizes():
    R = _reusable()
    res = R.solve(np.ones(2), np.zeros(3), np.ones(6))
    assert not res.ok and res.status == "NonFiniteInput: wrong data sizes for this structure"
    assert not R.solve(np.ones(3), np.zeros(4), np.ones(6)).ok
    assert not R.solve(np.ones(3), np.zeros(3), np.ones(5)).ok
    assert R.setups == 0


def test_shape_problems_name_the_input(no_solver):
    kw = _problem()
    res = qp.solve_qp(**dict(kw, b_eq=None))
    assert res.status == "InvalidInput: A_eq has shape (1, 4), expected (-1, 4) from its right-hand side and q"
    res = qp.solve_qp(**dict(kw, b_in=np.ones(3)))
    assert res.status == "InvalidInput: A_in has shape (2, 4), expected (3, 4) from its right-hand side and q"
    res = qp.solve_qp(**dict(kw, ub=np.ones(N - 1)))
    assert res.status == f"InvalidInput: ub has {N - 1} entries, expected {N}"


def test_a_failed_solve_reports_no_objective():
    kw = _problem()
    kw["A_eq"], kw["b_eq"] = sp.csc_matrix(np.ones((1, N))), np.array([10.0])    # sum 10 with |x| <= 1
    res = qp.solve_qp(**kw)
    assert not res.ok and res.x is None and res.status not in qp.OK_STATUSES
    assert np.isnan(res.objective) and res.iterations > 0


def test_reusable_qp_takes_integer_data():
    R = _reusable()
    res = R.solve([2, 2, 2], [-1, 0, 1], [1, 1, 1, 1, 1, 1])
    assert res.ok and res.x == pytest.approx([0.5, 0.0, -0.5], abs=1e-7)


def test_reusable_qp_refuses_a_mismatched_constraint_matrix():
    with pytest.raises(ValueError, match="A and P have different numbers of columns"):
        qp.ReusableQP(np.array([0, 1, 2, 3]), np.array([0, 1, 2]), sp.identity(4, format="csc"),
                      [clarabel.NonnegativeConeT(4)])


def test_reusable_qp_statuses(monkeypatch):
    class Sol:
        def __init__(self, status, x):
            self.status, self.x, self.obj_val, self.iterations = status, x, 1.5, 7

    class Fake:
        results = []

        def __init__(self, *a):
            pass

        def solve(self):
            return Fake.results.pop(0)

        def update(self, **kw):
            pass

    monkeypatch.setattr(qp.clarabel, "DefaultSolver", Fake)
    R = _reusable()
    good = (np.ones(3), np.zeros(3), np.ones(6))
    Fake.results = [Sol("SolverStatus.AlmostSolved", [0.0, 0.1, 0.2]), Sol("SolverStatus.Solved", [0.0, np.nan, 0.0]),
                    Sol("MaxIterations", [0.0, 0.0, 0.0]), Sol("Solved", [1.0, 1.0, 1.0])]
    res = R.solve(*good)
    assert res.ok and res.status == "AlmostSolved" and res.objective == 1.5 and res.iterations == 7
    res = R.solve(*good)
    assert not res.ok and res.x is None and res.status == "NonFiniteSolution" and np.isnan(res.objective)
    res = R.solve(*good)                      # a fresh set-up after the failure
    assert not res.ok and res.status == "MaxIterations" and R.setups == 2
    assert R.solve(*good).ok and R.setups == 3


def test_a_solve_stopped_early_reports_no_objective():
    """MaxIterations has a finite objective inside Clarabel; it must not come out."""
    res = qp.solve_qp(**_problem(), settings=qp.default_settings(max_iter=1))
    assert not res.ok and res.status == "MaxIterations" and res.x is None and np.isnan(res.objective)
