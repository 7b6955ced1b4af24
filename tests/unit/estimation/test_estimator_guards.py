"""The estimator's "f never increases" guards, its residual weights and its
initial guess, on the synthetic linear-plant data of tests/unit/estimation/test_estimator.py.

On clean data the solvers never return a worse point, so the guards never run
there (a review removed all four and Gauss-Newton's own acceptance test and the
suite stayed green). Here each solver is replaced, at the seam the estimator
calls (``least_squares`` imported by the estimation module,
``harness.control.qp.least_squares_qp``, ``ReusableQP.solve``, the module's
``gauss_newton``), by one that reports success with a point that is honestly
worse: the estimate must not move, f must not rise, and the sub-step must be
reported as kept.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import OptimizeResult

from harness.config import ModelParams
from harness.control import qp
from harness.estimation import estimator as E
from harness.estimation import model as M

from estimator_data import make_data, run
from estimator_data import _iv, _u  # noqa: F401  (shared with other tests)


@pytest.fixture(scope="module")
def data():
    return make_data(T_s=3.5)






def f_of(est, d, params, Y):
    """f of eq. (4) over every measured frame, from the model module alone."""
    a = params.as_array() if isinstance(params, ModelParams) else np.asarray(params)
    lay = M.build_layout(est.frames)
    r = M.residuals(a, Y, lay, _u(d, int(est.frames[-1]) + 1), d["tau"], est.weights)
    return float(r @ r)


def _step_next(est, d, k):
    return est.step(k, _iv(d, k), d["u"][k - 1])


def _before(est, d, k):
    """Y of every frame after frame k arrives, before any sub-step: the old Y
    and the new frame at its interval centre."""
    lo, hi = d["lo"][k], d["hi"][k]
    return np.vstack([est.Y, 0.5 * (lo + hi)])


# ----------------------------------------------------------- full-batch a-step


def test_a_step_rejects_a_solved_but_worse_point(data, monkeypatch):
    est, out = run(data, n_frames=130, kind="basic")
    prev = out[-1].params
    calls = []

    def worse(fun, x0, **kw):
        x = np.array(x0, dtype=float)
        x[M.I_CQQ] *= 1.5                   # far from the fit: f goes up
        x[M.I_CVQ] += 5.0
        r = fun(x)
        r0 = fun(np.asarray(x0, dtype=float))
        calls.append((float(r @ r), float(r0 @ r0)))
        return OptimizeResult(x=x, cost=0.5 * float(r @ r), status=1, success=True)

    monkeypatch.setattr(E, "least_squares", worse)
    k = 130
    Y0 = _before(est, data, k)
    e = _step_next(est, data, k)
    assert calls and all(fw > f0 for fw, f0 in calls)      # the fake really is worse
    assert "a:kept" in e.status and "a:ok" not in e.status
    assert e.params == prev                                # the estimate did not move
    assert e.cost <= f_of(est, data, prev, Y0) * (1 + 1e-12)
    assert not e.fallbacks                                 # kept is not a failure


def test_a_step_takes_a_solved_better_point(data, monkeypatch):
    """The other side of the guard: an honest improvement is taken."""
    est, out = run(data, n_frames=130, kind="basic")
    real = E.least_squares
    monkeypatch.setattr(E, "least_squares", lambda fun, x0, **kw: real(fun, x0, **kw))
    e = _step_next(est, data, 130)
    assert "a:ok" in e.status and e.params != out[-1].params


# ----------------------------------------------------------- full-batch Y-step


def test_y_step_rejects_a_solved_but_worse_point(data, monkeypatch):
    est, out = run(data, n_frames=130, kind="quantized", iterations=1)
    Y_old = est.Y

    def worse(M_, r, *, lb, ub, scale):
        # every free y to its upper bound: inside the box, a valid "Solved" point, but worse
        return qp.QPResult(np.asarray(ub, dtype=float).copy(), "Solved", True, 0.0, 5, 0.0)

    monkeypatch.setattr(qp, "least_squares_qp", worse)
    # the a-step must not move either, so that the test sees the Y-step alone
    monkeypatch.setattr(E, "least_squares", lambda fun, x0, **kw: OptimizeResult(
        x=np.asarray(x0, float), cost=0.5 * float(fun(np.asarray(x0, float)) @ fun(np.asarray(x0, float))),
        status=1, success=True))
    k = 130
    Y0 = _before(est, data, k)
    e = _step_next(est, data, k)
    f0 = f_of(est, data, out[-1].params, Y0)
    assert e.status[-1] == "y:kept", e.status
    np.testing.assert_array_equal(est.Y, Y0)               # no y and no z moved
    np.testing.assert_array_equal(est.Y[:-1], Y_old)
    assert e.cost <= f0 * (1 + 1e-12)


def test_y_step_worse_point_would_raise_f(data):
    """Precondition of the test above: the fake's point does raise f."""
    est, out = run(data, n_frames=130, kind="quantized", iterations=1)
    Y0 = _before(est, data, 130)
    Y_up = Y0.copy()
    Y_up[:, :2] = data["hi"][:131, :2]
    est.step(130, _iv(data, 130), data["u"][129])
    assert f_of(est, data, out[-1].params, Y_up) > 10 * f_of(est, data, out[-1].params, Y0)


# ------------------------------------------------------------ windowed a-step


def test_window_a_step_rejects_a_worse_point(data, monkeypatch):
    est, out = run(data, n_frames=130, kind="basic", window=40)
    prev = out[-1].params
    seen = []

    def worse(S, b0, tf_lower, max_iter=30, rtol=1e-10):
        b = np.array(b0, dtype=float)
        b[M.I_CQQ] *= 1.5
        b[M.I_CVQ] += 5.0
        r, r0 = S.residual(b), S.residual(np.asarray(b0, float))
        seen.append((float(r @ r), float(r0 @ r0)))
        return b, float(r @ r), 3

    monkeypatch.setattr(E, "gauss_newton", worse)
    k = 130
    Y0 = _before(est, data, k)
    e = _step_next(est, data, k)
    assert seen and all(fw > f0 for fw, f0 in seen)
    assert "a:kept" in e.status and "a:ok" not in e.status
    assert e.params == prev
    assert e.cost <= f_of(est, data, prev, Y0) * (1 + 1e-12)


# ------------------------------------------------------------ windowed Y-block


def test_window_y_block_rejects_a_solved_but_worse_point(data, monkeypatch):
    W = 40
    est, out = run(data, n_frames=150, kind="quantized", window=W, iterations=1)
    assert est.frames.size > 2 * W                       # the windowed blocks, not the full batch's
    monkeypatch.setattr(E, "gauss_newton", lambda S, b0, lb, max_iter=30, rtol=1e-10: (
        np.asarray(b0, float), float(S.residual(np.asarray(b0, float)) @ S.residual(np.asarray(b0, float))), 1))

    def worse(self, P_data, q, b):
        # the box's upper corner: b = [ub; -lb] in the solver's variables
        return qp.QPResult(np.asarray(b, float)[:self.n].copy(), "Solved", True, 0.0, 5, 0.0)

    monkeypatch.setattr(qp.ReusableQP, "solve", worse)
    k = 150
    Y0 = _before(est, data, k)
    e = _step_next(est, data, k)
    assert [s for s in e.status if s.startswith("y:")] == ["y:kept"], e.status
    np.testing.assert_array_equal(est.Y[:, :2], Y0[:, :2])   # no y moved (z has its closed form)
    f_before = f_of(est, data, out[-1].params, Y0)
    assert e.cost <= f_before * (1 + 1e-12)
    # the history block ran too (it follows a kept recent block) and was rejected as well:
    # the assertion on every y above covers its frames


# ---------------------------------------------------------------- Gauss-Newton


class _Atan:
    """r(b) = atan(b - c): the full Gauss-Newton step from |b - c| = 2 overshoots
    to |b - c| = 3.5 and raises the cost, so only a damped step may be taken."""

    def __init__(self, c):
        self.c = np.asarray(c, dtype=float)

    def residual(self, b):
        return np.arctan(np.asarray(b) - self.c)

    def normal_equations(self, b, r):
        J = np.diag(1.0 / (1.0 + (np.asarray(b) - self.c) ** 2))
        return J.T @ J, J.T @ r


def test_gauss_newton_only_takes_steps_that_lower_the_cost():
    S = _Atan(np.zeros(M.N_PARAMS))
    b0 = np.full(M.N_PARAMS, 2.0)
    f0 = float(S.residual(b0) @ S.residual(b0))
    for max_iter in (1, 2, 30):
        b, f, it = E.gauss_newton(S, b0, -1e9, max_iter=max_iter)
        assert f < f0 and f == pytest.approx(float(S.residual(b) @ S.residual(b)), rel=1e-12)
        assert 1 <= it <= max_iter
    b, f, _ = E.gauss_newton(S, b0, -1e9, max_iter=30)
    assert f < 1e-12 and np.max(np.abs(b)) < 1e-6


class _Scripted:
    """Unit normal equations (so a trial step is ``1 / (1 + mu)`` in every coordinate) and
    costs read from a script, one per residual call; records every point evaluated."""

    def __init__(self, costs):
        self.costs, self.points = list(costs), []

    def residual(self, b):
        self.points.append(np.array(b, dtype=float))
        return np.array([math.sqrt(self.costs[len(self.points) - 1])])

    def normal_equations(self, b, r):
        return np.eye(M.N_PARAMS), -np.ones(M.N_PARAMS)


@pytest.mark.parametrize("rejected, next_mu", [(5, 1e-5), (1, 0.0)], ids=["kept", "released"])
def test_gauss_newton_damping_schedule(rejected, next_mu):
    # Levenberg-Marquardt's damping: 0, then 1e-8 and x10 per rejected trial; after an
    # accepted step 0.1 of it, or 0 once at or below 1e-6 (5 rejections: accepted at
    # 1e-4, the next iteration starts at 1e-5; 1 rejection: at 1e-8, released)
    S = _Scripted([10.0] + [20.0] * rejected + [5.0, 4.0])
    E.gauss_newton(S, np.zeros(M.N_PARAMS), -1e9, max_iter=2)
    steps = [p - S.points[0] for p in S.points[1 : rejected + 2]]
    mus = [0.0] + [1e-8 * 10.0**i for i in range(rejected)]
    for step, mu in zip(steps, mus):
        assert step == pytest.approx(np.full(M.N_PARAMS, 1.0 / (1.0 + mu)), rel=1e-12)
    second = S.points[rejected + 2] - S.points[rejected + 1]
    assert second == pytest.approx(np.full(M.N_PARAMS, 1.0 / (1.0 + next_mu)), rel=1e-12)


def test_gauss_newton_keeps_t_f_on_its_bound():
    S = _Atan(np.zeros(M.N_PARAMS))
    b0 = np.full(M.N_PARAMS, 2.0)
    b, f, _ = E.gauss_newton(S, b0, 1.0, max_iter=30)
    assert b[M.I_TF] == pytest.approx(1.0, abs=1e-12)          # the unconstrained optimum is 0
    others = np.arange(M.N_PARAMS) != M.I_TF
    assert np.max(np.abs(b[others])) < 1e-6
    assert f == pytest.approx(math.atan(1.0) ** 2, rel=1e-9)


# ------------------------------------------------------------------ weighting


@pytest.fixture(scope="module")
def uneven():
    """The same data with intervals widened unevenly (each still holds the truth)."""
    d = make_data(T_s=3.0, seed=5)
    rng = np.random.default_rng(9)
    q = d["hi"] - d["lo"]
    d = dict(d)
    d["lo"] = d["lo"] - rng.uniform(0, 3, q.shape) * q
    d["hi"] = d["hi"] + rng.uniform(0, 3, q.shape) * q
    return d


def test_interval_weights_are_the_median_widths_before_start(uneven):
    est, out = run(uneven, n_frames=150, kind="basic")
    n0 = 101                                      # frames 0 .. 100 (t <= start_s = 2 s)
    expected = np.median(uneven["hi"][:n0] - uneven["lo"][:n0], axis=0)
    np.testing.assert_allclose(est.weights, expected, rtol=1e-12)
    # frozen from then on although later frames have other widths
    assert not np.allclose(np.median(uneven["hi"][:150] - uneven["lo"][:150], axis=0), expected, rtol=1e-3)
    # and f is the residual sum weighted by them
    Y = est.Y
    lay = M.build_layout(est.frames)
    a = out[-1].params.as_array()
    r_unit = M.residuals(a, Y, lay, _u(uneven, 150), uneven["tau"], None)
    E_unit = M.modeling_error(a, Y, lay, _u(uneven, 150), uneven["tau"])
    ez = r_unit[E_unit.size:]
    f_manual = float(np.sum((E_unit / expected[:2]) ** 2) + np.sum((ez / expected[2]) ** 2))
    assert out[-1].cost == pytest.approx(f_manual, rel=1e-9)


def test_unweighted_is_the_papers_sum_and_differs(uneven):
    est_n, out_n = run(uneven, n_frames=150, kind="basic", weighting="none")
    est_i, out_i = run(uneven, n_frames=150, kind="basic")
    assert est_n.weights == (1.0, 1.0, 1.0)
    a = out_n[-1].params.as_array()
    r = M.residuals(a, est_n.Y, M.build_layout(est_n.frames), _u(uneven, 150), uneven["tau"], None)
    assert out_n[-1].cost == pytest.approx(float(r @ r), rel=1e-9)
    # pixels outweigh radians by ~1e6 unweighted: a different fit, not a rescaled one
    pn, pi = out_n[-1].params.as_array(), out_i[-1].params.as_array()
    assert np.max(np.abs(pn / pi - 1)) > 1e-3


# ------------------------------------------------------------- initial guess


def test_initial_guess_seeds_the_first_a_step(data, monkeypatch):
    init = ModelParams(t_f=9.0, C_v_to_v=0.7, C_v_to_q=3.0, C_theta_to_v=0.9, theta_0=0.01,
                       C_theta_to_q=-7.0, C_q_to_q=-2.0, C_de_to_q=-8.0, delta_0=-0.02, C_w=900.0)
    starts = []
    real = E.least_squares

    def spy(fun, x0, **kw):
        starts.append(np.array(x0, dtype=float))
        return real(fun, x0, **kw)

    monkeypatch.setattr(E, "least_squares", spy)
    run(data, n_frames=101, kind="basic", initial=init)
    np.testing.assert_allclose(starts[0], M.to_offset_form(init.as_array()), rtol=1e-15)
    starts.clear()
    run(data, n_frames=101, kind="basic")
    assert not np.allclose(starts[0], M.to_offset_form(init.as_array()))


def test_unusable_initial_guess_is_refused(data):
    bad = ModelParams(t_f=1.0, C_v_to_v=1.0, C_v_to_q=0.0, C_theta_to_v=1.0, theta_0=0.0,
                      C_theta_to_q=-10.0, C_q_to_q=-3.0, C_de_to_q=-10.0, delta_0=0.0, C_w=100.0)
    with pytest.raises(E.EstimatorInputError, match="t_f must exceed"):
        run(data, n_frames=101, kind="basic", initial=bad)
