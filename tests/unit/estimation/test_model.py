"""Tests of harness.estimation.model: the modeling error, its linear form and Jacobians.

Independent cross-checks: the modeling error against explicit two-step
propagation of the recovered state (step_state), the analytic Jacobians
against central finite differences.
"""

import numpy as np
import pytest

from harness.estimation import model as M
from model_problems import TAU, PARAMS, _random_problem  # noqa: F401  (shared with other tests)



def simulate(a, n, u, x0=(0.0, 0.11, 0.0, 0.0)):
    xs = [np.asarray(x0, float)]
    for k in range(n - 1):
        xs.append(M.step_state(xs[-1], u[k], a, k, TAU))
    xs = np.array(xs)
    y = M.outputs(xs)
    z = M.width_signal(a, np.arange(n) * TAU)
    return xs, np.column_stack([y, z])


def test_modeling_error_zero_on_model_outputs():
    n = 200
    rng = np.random.default_rng(1)
    u = np.deg2rad(rng.uniform(-3, 3, n))
    _, Y = simulate(PARAMS, n, u)
    lay = M.build_layout(np.arange(n))
    E = M.modeling_error(PARAMS, Y, lay, u, TAU)
    assert E.shape == (n - 2, 2)
    # exact model outputs: the modeling error is zero to rounding
    assert np.max(np.abs(E)) < 1e-12
    assert M.cost(PARAMS, Y, lay, u, TAU) < 1e-20


def test_modeling_error_equals_two_step_prediction():
    """E(k) = C x_hat(k) - y(k), x_hat propagated from the recovered x(k-2)."""
    rng = np.random.default_rng(2)
    n = 30
    Y = np.column_stack([rng.normal(0, 0.05, n), rng.normal(0, 0.05, n), rng.uniform(80, 120, n)])
    u = rng.normal(0, 0.05, n)
    frames = np.arange(n)
    E = M.modeling_error(PARAMS, Y, M.build_layout(frames), u, TAU)
    for j, k in enumerate(range(2, n)):
        x = M.recover_state(PARAMS, Y[k - 2, :2], Y[k - 1, :2], k - 2, TAU)
        x = M.step_state(x, u[k - 2], PARAMS, k - 2, TAU)
        # the recovered state reproduces y(k-1) exactly (observability, r = 2)
        np.testing.assert_allclose(M.outputs(x), Y[k - 1, :2], atol=1e-12)
        x = M.step_state(x, u[k - 1], PARAMS, k - 1, TAU)
        np.testing.assert_allclose(E[j], M.outputs(x) - Y[k, :2], atol=1e-12)


def test_missing_frames_drop_residuals_but_keep_time_index():
    frames = np.array([0, 1, 2, 3, 5, 6, 7, 9, 10])
    lay = M.build_layout(frames)
    np.testing.assert_array_equal(frames[lay.pos], [2, 3, 7])
    rng = np.random.default_rng(3)
    n = 11
    Yfull = np.column_stack([rng.normal(0, 0.05, n), rng.normal(0, 0.05, n), rng.uniform(80, 120, n)])
    u = rng.normal(0, 0.05, n)
    Efull = M.modeling_error(PARAMS, Yfull, M.build_layout(np.arange(n)), u, TAU)
    E = M.modeling_error(PARAMS, Yfull[frames], lay, u, TAU)
    np.testing.assert_allclose(E, Efull[[0, 1, 5]], atol=0)


def test_wrong_observability_index_rejected():
    with pytest.raises(M.ModelError):
        M.build_layout(np.arange(5), observability_index=3)




@pytest.mark.parametrize("offsets", [False, True])
@pytest.mark.parametrize("weights", [None, (1e-3, 2e-3, 1.0)])
def test_linear_form_reproduces_residuals(weights, offsets):
    for seed in range(3):
        a, Y, lay, u = _random_problem(seed)
        if offsets:
            a = M.to_offset_form(a)
        Q, r = M.linear_form(a, lay, u, TAU, weights, offsets=offsets)
        res = M.residuals(a, Y, lay, u, TAU, weights, offsets=offsets)
        # tolerance: rounding of terms up to ~1e3 (g0 ~ 400 times rad values)
        np.testing.assert_allclose(Q @ Y.ravel() - r, res, rtol=0, atol=1e-9 * max(1, np.abs(res).max()))


def test_offset_form_round_trip_and_same_residuals():
    a, Y, lay, u = _random_problem(1)
    b = M.to_offset_form(a)
    np.testing.assert_allclose(M.from_offset_form(b), a, rtol=1e-14)
    np.testing.assert_allclose(M.residuals(b, Y, lay, u, TAU, offsets=True),
                               M.residuals(a, Y, lay, u, TAU), rtol=1e-12, atol=1e-14)
    # a zero gain keeps the fallback offset
    b0 = b.copy()
    b0[M.I_CTV] = 0.0
    assert M.from_offset_form(b0, fallback=a)[M.I_TH0] == a[M.I_TH0]


@pytest.mark.parametrize("offsets", [False, True])
@pytest.mark.parametrize("weights", [None, (1e-3, 2e-3, 1.0)])
def test_jacobian_a_matches_finite_differences(weights, offsets):
    for seed in range(3):
        a, Y, lay, u = _random_problem(seed)
        if offsets:
            a = M.to_offset_form(a)
        J = M.jacobian_a(a, Y, lay, u, TAU, weights, offsets=offsets)
        Jfd = np.empty_like(J)
        for j in range(10):
            h = 1e-5 * max(1.0, abs(a[j]))
            ap, am = a.copy(), a.copy()
            ap[j] += h
            am[j] -= h
            Jfd[:, j] = (M.residuals(ap, Y, lay, u, TAU, weights, offsets=offsets)
                         - M.residuals(am, Y, lay, u, TAU, weights, offsets=offsets)) / (2 * h)
        # central differences, h = 1e-5: truncation ~h^2 (1e-10 relative), rounding
        # ~eps * |terms| / h with terms up to ~20/w; a wrong derivative is off by O(1)
        scale = np.abs(Jfd).max(axis=0) + 1e-12
        assert np.max(np.abs(J - Jfd) / scale) < 1e-6


def test_jacobian_Y_is_Q_and_matches_finite_differences():
    a, Y, lay, u = _random_problem(5)
    w = (1e-3, 2e-3, 1.0)
    Q, _ = M.linear_form(a, lay, u, TAU, w)
    Qd = Q.toarray()
    y = Y.ravel()
    for j in range(y.size):
        h = 1e-6 * max(1.0, abs(y[j]))
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        col = (M.residuals(a, yp.reshape(-1, 3), lay, u, TAU, w)
               - M.residuals(a, ym.reshape(-1, 3), lay, u, TAU, w)) / (2 * h)
        # the residual is linear in Y: only rounding, relative to the residual size / h
        np.testing.assert_allclose(col, Qd[:, j], rtol=1e-5, atol=1e-3)
    # structure: 6 non-zeros per modeling-error row at most, one per z row
    assert Q.nnz <= 6 * lay.n_model_rows + lay.n_frames


def test_recover_state_inverts_outputs():
    rng = np.random.default_rng(4)
    x = rng.normal(0, 0.1, 4)
    x1 = M.step_state(x, 0.01, PARAMS, 10, TAU)
    xr = M.recover_state(PARAMS, M.outputs(x), M.outputs(x1), 10, TAU)
    np.testing.assert_allclose(xr, x, atol=1e-12)


def test_evaluation_after_t_f_rejected():
    a, Y, lay, u = _random_problem(0)
    a[M.I_TF] = 0.3
    with pytest.raises(M.ModelError):
        M.residuals(a, Y, lay, u, TAU)


def test_offset_system_matches_residuals_and_jacobian():
    rng = np.random.default_rng(7)
    n = 120
    frames = np.flatnonzero(rng.uniform(size=n) > 0.1)
    lay = M.build_layout(frames)
    Y = np.column_stack([rng.normal(0, 0.05, frames.size), rng.normal(0, 0.05, frames.size),
                         rng.uniform(80, 120, frames.size)])
    u = rng.normal(0, 0.05, n)
    b = M.to_offset_form(PARAMS)
    w = (1e-3, 9e-4, 1.0)
    S = M.OffsetSystem(lay, Y, u, TAU, w)
    r0 = M.residuals(b, Y, lay, u, TAU, w, offsets=True)
    J0 = M.jacobian_a(b, Y, lay, u, TAU, w, offsets=True)
    np.testing.assert_allclose(S.residual(b), r0, rtol=1e-12, atol=1e-12 * np.abs(r0).max())
    H, g = S.normal_equations(b, r0)
    np.testing.assert_allclose(H, J0.T @ J0, rtol=1e-10, atol=1e-12 * np.abs(J0.T @ J0).max())
    np.testing.assert_allclose(g, J0.T @ r0, rtol=1e-10, atol=1e-12 * np.abs(J0.T @ r0).max())
    bad = b.copy()
    bad[M.I_TF] = frames[-1] * TAU
    with pytest.raises(M.ModelError):
        S.residual(bad)


def test_y_row_coefficients_are_linear_form_blocks():
    rng = np.random.default_rng(8)
    n = 60
    frames = np.flatnonzero(rng.uniform(size=n) > 0.15)
    lay = M.build_layout(frames)
    u = rng.normal(0, 0.05, n)
    b = M.to_offset_form(PARAMS)
    w = (1e-3, 9e-4, 2.0)
    C, c = M.y_row_coefficients(b, lay, u, TAU, w)
    Q, r = M.linear_form(b, lay, u, TAU, w, offsets=True)
    Qd = Q.toarray()
    for j, i in enumerate(lay.pos):
        cols = [3 * (i - 2), 3 * (i - 2) + 1, 3 * (i - 1), 3 * (i - 1) + 1, 3 * i, 3 * i + 1]
        np.testing.assert_array_equal(Qd[2 * j:2 * j + 2][:, cols], C[j])
        np.testing.assert_array_equal(-r[2 * j:2 * j + 2], c[j])
