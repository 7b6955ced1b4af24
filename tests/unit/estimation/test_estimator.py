"""Tests of harness.estimation.estimator on synthetic data from the linear model.

The data: the LinearPlant (headwind5 geometry) driven by the §VII excitation
and then a slow sine, outputs quantized ideally (y1, y2 in 1/fx-rad bins with
fx ~ 1116 px, z in 1-px bins, random bin phase). Cross-checks: the Y-step
against scipy.optimize.lsq_linear, the oracle against the true parameters.
"""

import copy
import math

import clarabel
import numpy as np
import pytest
import scipy.sparse as sp
from scipy.optimize import lsq_linear

from harness.estimation import estimator as E
from harness.estimation import model as M
from harness.control import qp
from harness.config import PARAM_KEYS
from harness.errors import SettingsError
from harness.vision.measurement import OutputIntervals
from estimator_data import make, make_data, run









def rel_err(params, truth, key):
    return abs(getattr(params, key) / getattr(truth, key) - 1.0)


@pytest.fixture(scope="module")
def data():
    return make_data()


@pytest.fixture(scope="module")
def runs(data):
    return {kind: run(data, kind=kind) for kind in ("basic", "quantized")}


def test_collects_before_start_then_estimates(data):
    est, out = run(data, n_frames=120, kind="basic")
    for e in out[:100]:                           # t < start_s = 2 s
        assert not e.ok and e.params is None and math.isnan(e.cost)
        assert "collecting" in e.status
    assert out[1].y_hat.shape == (2, 3) and out[1].y_hat_frames == (0, 1)
    assert all(e.ok for e in out[100:])
    assert out[-1].y_hat_frames == (118, 119)
    with pytest.raises(ValueError):
        out[-1].y_hat[0, 0] = 1.0                 # read-only


def test_oracle_recovers_true_parameters(data):
    est, out = run(data, n_frames=200, kind="oracle")
    a = out[-1].params.as_array()
    b = data["truth"].as_array()
    # exact data from the exact model: the cost's zero is the truth
    np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-8)
    assert out[-1].cost < 1e-12


def test_quantized_much_better_than_basic_on_flight_path_gains(runs, data):
    truth = data["truth"]
    eb = runs["basic"][1][-1].params
    eq = runs["quantized"][1][-1].params
    for key in ("C_v_to_v", "C_theta_to_v"):
        # acceptance-style criterion: quantized error <= 1/5 of basic's
        # (measured: basic ~40x off, quantized ~0.5x)
        assert rel_err(eq, truth, key) <= rel_err(eb, truth, key) / 5, key
    # an occasional Clarabel InsufficientProgress near the optimum is kept-last, not fatal
    assert sum(runs["quantized"][1][-1].fallbacks.values()) <= 0.01 * 2 * len(runs["quantized"][1])
    assert not runs["basic"][1][-1].fallbacks


def test_cost_never_increases_within_an_iteration(runs):
    est = copy.deepcopy(runs["quantized"][0])      # the module's run stays as it was
    f = est.cost()
    for _ in range(4):
        est._steps.a_step()
        fa = est.cost()
        est._steps.y_step()
        fy = est.cost()
        assert fa <= f and fy <= fa
        f = fy


def test_cost_never_increases_during_a_run(data):
    """Every call's sub-steps: f after the call <= f of the same data before it."""
    est = make(data["tau"], kind="quantized")
    lo, hi = data["lo"], data["hi"]
    for k in range(160):
        iv = OutputIntervals(lo[k, 0], hi[k, 0], lo[k, 1], hi[k, 1], lo[k, 2], hi[k, 2])
        e = est.step(k, iv, data["u"][k - 1] if k else 0.0)
        if e.ok:
            f_after = e.cost
            est._steps.a_step()
            est._steps.y_step()
            assert est.cost() <= f_after


def test_y_step_matches_lsq_linear(data):
    est, _ = run(data, n_frames=130, kind="quantized")
    lay = est._layout()
    lo, hi = est._store.lo[:est._store.n], est._store.hi[:est._store.n]
    Q, r = M.linear_form(est._b, lay, est._u, est.tau, est._weights, offsets=True)
    # reference: the whole 3n-variable box-constrained problem, dense BVLS
    ref = lsq_linear(Q.toarray(), r, bounds=(lo.ravel(), hi.ravel()), method="bvls", tol=1e-14)
    f_ref = float(np.sum((Q @ ref.x - r) ** 2))
    status = est._steps.y_step()
    assert status in ("y:Solved", "y:AlmostSolved", "y:kept")
    Y1 = est._store.Y[:est._store.n]
    f_qp = float(np.sum((Q @ Y1.ravel() - r) ** 2))
    assert np.all(Y1 >= lo) and np.all(Y1 <= hi)
    # same minimum to 1e-6 (relative), and the same minimizer to 1e-6 of an interval width
    assert abs(f_qp - f_ref) <= 1e-6 * max(f_ref, 1e-12)
    width = (hi - lo).ravel()
    assert np.max(np.abs(Y1.ravel() - ref.x) / width) < 1e-6 or abs(f_qp - f_ref) < 1e-9


def test_missing_frames_are_skipped(data):
    d = make_data(T_s=4.0, seed=3, drop=0.1)
    est, out = run(d, kind="quantized")
    e = out[-1]
    assert e.ok and not e.fallbacks
    assert np.all(np.isfinite(e.params.as_array()))
    assert e.n_frames == int(np.count_nonzero(~d["missing"]))
    np.testing.assert_array_equal(est.frames, np.flatnonzero(~d["missing"]))
    # a missing frame leaves the estimate as it was
    k = int(np.flatnonzero(d["missing"][100:])[0]) + 100
    assert out[k].params == out[k - 1].params and "no_new_frame" in out[k].status


def test_failed_qp_never_feeds_downstream(data, monkeypatch):
    est, _ = run(data, n_frames=120, kind="quantized")
    Y_before = est.Y
    monkeypatch.setattr(qp, "least_squares_qp", lambda *a, **k: qp._failure("MaxIterations"))
    lo, hi = data["lo"], data["hi"]
    k = 120
    e = est.step(k, OutputIntervals(lo[k, 0], hi[k, 0], lo[k, 1], hi[k, 1], lo[k, 2], hi[k, 2]),
                 data["u"][k - 1])
    assert e.fallbacks["y_step_MaxIterations"] == 2      # one per iteration
    np.testing.assert_array_equal(est.Y[:-1], Y_before)  # old frames untouched
    assert e.ok and np.all(np.isfinite(e.params.as_array()))


def test_failed_a_step_keeps_last_estimate(data, monkeypatch):
    est, out = run(data, n_frames=120, kind="basic")

    def boom(*a, **k):
        raise ValueError("synthetic failure")

    monkeypatch.setattr(E, "least_squares", boom)
    lo, hi = data["lo"], data["hi"]
    k = 120
    e = est.step(k, OutputIntervals(lo[k, 0], hi[k, 0], lo[k, 1], hi[k, 1], lo[k, 2], hi[k, 2]),
                 data["u"][k - 1])
    assert e.fallbacks["a_step_failed"] == 1
    assert e.params == out[-1].params


def test_bad_intervals_counted_and_skipped(data):
    est, out = run(data, n_frames=110, kind="basic")
    e = est.step(110, OutputIntervals(0.0, float("nan"), 0.0, 1e-3, 100.0, 101.0), data["u"][109])
    assert e.fallbacks["bad_intervals"] == 1 and e.params == out[-1].params


def test_window_basic_matches_full_batch(data):
    """basic has no Y-step, so a window changes only the a-step's solver (Gauss-Newton
    on the normal equations instead of least_squares): same minimizer."""
    _, full = run(data, n_frames=250, kind="basic")
    est, win = run(data, n_frames=250, kind="basic", window=60)
    assert win[-1].n_frames == 250                  # every frame stays in the cost
    np.testing.assert_allclose(win[-1].params.as_array(), full[-1].params.as_array(), rtol=1e-6)
    assert win[-1].cost <= full[-1].cost * (1 + 1e-9)


def test_window_covering_the_run_is_the_full_batch(data):
    """window >= frames: the fast path solves the very subproblems of the reference."""
    _, full = run(data, n_frames=170, kind="quantized")
    _, win = run(data, n_frames=170, kind="quantized", window=10_000)
    np.testing.assert_allclose(win[-1].params.as_array(), full[-1].params.as_array(), rtol=1e-4)
    assert abs(win[-1].cost / full[-1].cost - 1) < 1e-3


def test_window_is_the_full_batch_up_to_two_windows(data):
    """Up to 2 W frames the windowed Y-step is one block of every frame (the full
    batch's, at the cost of the two blocks it does later): same estimates."""
    _, full = run(data, n_frames=170, kind="quantized")
    _, win = run(data, n_frames=170, kind="quantized", window=85)
    np.testing.assert_allclose(win[-1].params.as_array(), full[-1].params.as_array(), rtol=1e-4)
    assert abs(win[-1].cost / full[-1].cost - 1) < 1e-3


def test_window_agrees_with_full_batch(runs, data):
    """W = 100 at 3 iterations per frame (headwind5-realtime's setting) vs the full
    batch at 2 on the same 350 frames. Tolerances: the well-determined parameters
    (t_f, C_w, the pitch dynamics) within 3 %, the flight-path gains (which the
    full batch leaves far from converged) within 30 %, f within a factor 2. (The
    10 % criterion on the errors is a statement about medians over many runs:
    scenarios/sweeps/window-linear.yaml.)"""
    est, win = run(data, kind="quantized", window=100, iterations=3)
    full = runs["quantized"][1][-1]
    a_w, a_f = win[-1].params.as_array(), full.params.as_array()
    for key in ("t_f", "C_w", "C_v_to_q", "C_theta_to_q", "C_q_to_q", "C_de_to_q"):
        i = PARAM_KEYS.index(key)
        assert abs(a_w[i] / a_f[i] - 1) < 0.03, key
    for key in ("C_v_to_v", "C_theta_to_v"):
        i = PARAM_KEYS.index(key)
        assert abs(a_w[i] / a_f[i] - 1) < 0.30, key
    assert win[-1].cost < 2 * full.cost
    assert not win[-1].fallbacks
    # set up once per size: one block of every frame while n <= 2W (sizes 2n for the
    # n = 101 .. 200 frames measured from start_s on), then the fixed W-frame blocks
    n_start = int(round(2.0 / data["tau"])) + 1
    assert est.stats["qp_setups"] == (2 * 100 - n_start + 1) + 1


def test_window_cost_never_increases(data):
    """Window mode: f after every sub-step <= f before it, per call and per iteration."""
    est = make(data["tau"], kind="quantized", window=40)
    lo, hi = data["lo"], data["hi"]
    for k in range(190):
        iv = OutputIntervals(lo[k, 0], hi[k, 0], lo[k, 1], hi[k, 1], lo[k, 2], hi[k, 2])
        e = est.step(k, iv, data["u"][k - 1] if k else 0.0)
        if e.ok:
            f = e.cost
            for _ in range(2):
                est._steps.a_step()
                fa = est.cost()
                est._steps.y_step()
                fy = est.cost()
                assert fa <= f and fy <= fa
                f = fy
    assert est._steps.i0 == 190 - 40 and not e.fallbacks


def test_window_history_blocks_cover_every_frame_and_move(data, monkeypatch):
    """The cycling history block reaches every older frame, and its boundaries
    alternate between two phases half a block apart (so none stays put)."""
    W = 20
    est = make(data["tau"], kind="quantized", window=W)
    calls = []
    real = est._steps._y_block

    def spy(i0, i1, update_z):
        calls.append((est._store.n, i0, i1, update_z))
        return real(i0, i1, update_z)

    monkeypatch.setattr(est._steps, "_y_block", spy)
    lo, hi = data["lo"], data["hi"]
    for k in range(220):
        iv = OutputIntervals(lo[k, 0], hi[k, 0], lo[k, 1], hi[k, 1], lo[k, 2], hi[k, 2])
        est.step(k, iv, data["u"][k - 1] if k else 0.0)
    history = [(n, i0, i1) for n, i0, i1, z in calls if not z]
    recent = [(n, i0, i1) for n, i0, i1, z in calls if z]
    assert recent and all(i1 == n and i1 - i0 == min(W, n) for n, i0, i1 in recent)
    assert history and all(0 <= i0 < i1 <= n - W and i1 - i0 <= W for n, i0, i1 in history)
    starts = {i0 % W for n, i0, i1 in history if i1 - i0 == W and i1 < n - W}
    assert {0, W // 2} <= starts
    # the last 60 frames' calls touch every history frame of the run's end
    n_end = calls[-1][0]
    seen = np.zeros(n_end - W, bool)
    for n, i0, i1 in history[-60:]:
        seen[i0:i1] = True
    assert seen.all()


def test_window_y_block_matches_lsq_linear(data):
    """One windowed Y block against dense BVLS over the same variables, the rest held."""
    est, _ = run(data, n_frames=170, kind="quantized", window=50)
    n, i0 = est._store.n, est._steps.i0
    lay = est._layout()
    Y0 = est._cost_Y().copy()
    Q, r = M.linear_form(est._b, lay, est._u, est.tau, est._weights, offsets=True)
    Qd = Q.toarray()
    cols = np.array([3 * i + j for i in range(i0, n) for j in (0, 1)])
    # z in closed form first (the block does that too), then BVLS on the block's y
    a = est._b
    Yz = Y0.copy()
    Yz[:, 2] = np.clip(a[M.I_CW] / (a[M.I_TF] - lay.frames * est.tau), est._store.lo[:n, 2],
                       est._store.hi[:n, 2])
    rest = np.setdiff1d(np.arange(3 * n), cols)
    rhs = r - Qd[:, rest] @ Yz.ravel()[rest]
    lo = est._store.lo[i0:n, :2].ravel()
    hi = est._store.hi[i0:n, :2].ravel()
    ref = lsq_linear(Qd[:, cols], rhs, bounds=(lo, hi), method="bvls", tol=1e-14)
    f_ref = float(np.sum((Qd[:, cols] @ ref.x - rhs) ** 2))
    status = est._steps._y_block(i0, n, update_z=True)
    assert status in ("y:Solved", "y:AlmostSolved", "y:kept")
    Y1 = est._cost_Y()
    np.testing.assert_array_equal(Y1[:i0, :2], Y0[:i0, :2])       # older y held
    np.testing.assert_allclose(Y1[:, 2], Yz[:, 2])
    f_qp = float(np.sum((Q @ Y1.ravel() - r) ** 2))
    assert abs(f_qp - f_ref) <= 1e-6 * max(f_ref, 1e-12)
    # the same minimizer over the block's y, to 1e-6 of an interval width
    y_block = Y1[i0:n, :2].ravel()
    width = hi - lo
    assert np.max(np.abs(y_block - ref.x) / width) < 1e-6 or abs(f_qp - f_ref) < 1e-9
    assert np.all(Y1[:, 2] >= est._store.lo[:n, 2]) and np.all(Y1[:, 2] <= est._store.hi[:n, 2])


def test_window_failed_qp_never_feeds_downstream(data, monkeypatch):
    est, _ = run(data, n_frames=150, kind="quantized", window=40)
    Y_before = est.Y
    monkeypatch.setattr(qp.ReusableQP, "solve", lambda *a, **k: qp._failure("MaxIterations"))
    lo, hi = data["lo"], data["hi"]
    k = 150
    e = est.step(k, OutputIntervals(lo[k, 0], hi[k, 0], lo[k, 1], hi[k, 1], lo[k, 2], hi[k, 2]),
                 data["u"][k - 1])
    assert e.fallbacks["y_step_MaxIterations"] == 2
    np.testing.assert_array_equal(est.Y[:-1, :2], Y_before[:, :2])
    assert e.ok and np.all(np.isfinite(e.params.as_array()))


def test_reusable_qp_matches_solve_qp():
    rng = np.random.default_rng(4)
    nv = 40
    indptr, indices = E.band_pattern(nv, E.Y_BANDWIDTH)
    eye = sp.identity(nv, format="csc")
    A = sp.vstack([eye, -eye], format="csc")
    R = qp.ReusableQP(indptr, indices, A, [clarabel.NonnegativeConeT(2 * nv)])
    for _ in range(3):
        B = sp.random(60, nv, density=0.1, random_state=rng) + sp.diags(np.ones(nv), shape=(60, nv))
        P = (B.T @ B).toarray()
        band = np.abs(np.subtract.outer(np.arange(nv), np.arange(nv))) <= E.Y_BANDWIDTH
        P = P * band
        P = P + nv * np.eye(nv) * 0.1
        q = rng.normal(size=nv)
        Pu = sp.csc_matrix(np.triu(P))
        data = np.array([P[i, j] for j in range(nv) for i in indices[indptr[j]:indptr[j + 1]]])
        res = R.solve(data, q, np.ones(2 * nv))
        ref = qp.solve_qp(Pu + sp.triu(Pu, 1).T, q, lb=-np.ones(nv), ub=np.ones(nv))
        assert res.ok and ref.ok
        np.testing.assert_allclose(res.x, ref.x, atol=1e-6)
    assert R.setups == 1


def test_config_validation():
    for bad in (dict(weighting="sqrt"), dict(window=5), dict(window="last"),
                dict(iterations=0), dict(observability_index=3)):
        with pytest.raises(SettingsError, match=next(iter(bad))):
            make(0.02, **bad)
    est = make(0.02)
    est.step(0, None, 0.0)
    with pytest.raises(E.EstimatorInputError):
        est.step(2, None, 0.0)


def test_oracle_needs_truth():
    est = make(0.02, kind="oracle")
    with pytest.raises(E.EstimatorInputError):
        est.step(0, OutputIntervals(0, 1e-3, 0, 1e-3, 100, 101), 0.0)


def test_initial_guess_is_data_driven(data):
    est, out = run(data, n_frames=101, kind="basic", iterations=1)
    # t_f and C_w from the 1/z line fit are within a few percent before any a-step
    est2 = make(data["tau"], kind="basic")
    for k in range(100):
        lo, hi = data["lo"][k], data["hi"][k]
        est2.step(k, OutputIntervals(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]), data["u"][k - 1] if k else 0.0)
    est2._initialize()
    a0 = est2._a_out
    assert abs(a0[M.I_TF] / data["truth"].t_f - 1) < 0.05
    assert abs(a0[M.I_CW] / data["truth"].C_w - 1) < 0.05


def test_window_iterates_a_steps_to_convergence_only_up_to_two_windows(data, monkeypatch):
    """Beyond 2 W frames an a-step between Y-steps is one Gauss-Newton step and the Y-step's
    QPs stop at Y_QP_TOL; up to 2 W frames (the full batch's phase) neither is cut."""
    calls, tols = [], set()
    real_gn, real_qp = E.gauss_newton, E.WindowedSteps._window_qp

    def gn(S, b0, lb, max_iter=30, rtol=1e-10):
        calls.append((S.n, max_iter))
        return real_gn(S, b0, lb, max_iter=max_iter, rtol=rtol)

    def window_qp(self, nv, tol):
        tols.add((self.est._store.n > 2 * self.window, tol))
        return real_qp(self, nv, tol)

    monkeypatch.setattr(E, "gauss_newton", gn)
    monkeypatch.setattr(E.WindowedSteps, "_window_qp", window_qp)
    W = 60                                                    # estimation starts at frame 100
    _, out = run(data, n_frames=170, kind="quantized", window=W, iterations=2)
    assert out[-1].ok and not out[-1].fallbacks
    assert {it for n, it in calls if n <= 2 * W} == {E.A_MAX_ITER}
    assert {it for n, it in calls if n > 2 * W} == {E.A_ALTERNATING_ITER}
    assert tols == {(False, None), (True, E.Y_QP_TOL)}
    calls.clear()
    run(data, n_frames=170, kind="basic", window=W)              # no Y-steps: always to convergence
    assert {it for _, it in calls} == {E.A_MAX_ITER}
