"""Details of harness.estimation.model the cross-checks of test_model.py leave open.

Each test here was written against a surviving mutant (tests/MUTANTS.md): the
cost's weights and offset form, error messages, float64 evaluation of
single-precision inputs, the layout's edge cases.
"""

from __future__ import annotations

import numpy as np
import pytest

from harness.estimation import model as M

from model_problems import PARAMS, TAU, _random_problem


@pytest.mark.parametrize("offsets", [False, True])
def test_cost_is_the_squared_weighted_residual(offsets):
    a, Y, lay, u = _random_problem(3)
    if offsets:
        a = M.to_offset_form(a)
    w = (1e-3, 2e-3, 0.5)
    for weights in (None, w):
        res = M.residuals(a, Y, lay, u, TAU, weights, offsets=offsets)
        assert M.cost(a, Y, lay, u, TAU, weights, offsets=offsets) == pytest.approx(float(res @ res), rel=1e-14)
    # weights matter (a cost that ignored them would be the unweighted one) ...
    assert M.cost(a, Y, lay, u, TAU, w, offsets=offsets) > 100 * M.cost(a, Y, lay, u, TAU, offsets=offsets)
    # ... and so does the form: b read as a (or a as b) is another point (weighted,
    # so that the modeling rows, where the offsets enter, dominate the z rows)
    b = M.to_offset_form(a) if not offsets else M.from_offset_form(a)
    f = M.cost(a, Y, lay, u, TAU, w, offsets=offsets)
    assert f == pytest.approx(M.cost(b, Y, lay, u, TAU, w, offsets=not offsets), rel=1e-9)
    # the forms differ by far more than the 1e-14 the first loop resolves
    assert f != pytest.approx(M.cost(a, Y, lay, u, TAU, w, offsets=not offsets), rel=1e-9)


def test_recover_state_computes_in_double_precision():
    # single-precision outputs are read as float64: the state is the float64 one exactly
    # (a float32 sum y1 + y2 is rounded to 24 bits in about half the draws: 50 draws)
    rng = np.random.default_rng(9)
    for _ in range(50):
        y0, y1 = rng.normal(0, 0.05, 2).astype(np.float32), rng.normal(0, 0.05, 2).astype(np.float32)
        got = M.recover_state(PARAMS, y0, y1, 10, TAU)
        want = M.recover_state(PARAMS, y0.astype(float), y1.astype(float), 10, TAU)
        assert got.dtype == np.float64 and np.array_equal(got, want)


def test_recover_state_at_or_after_t_f_says_so():
    k_at = round(PARAMS.t_f / TAU)
    with pytest.raises(M.ModelError, match=r"^frame k_prev is not before t_f$"):
        M.recover_state(PARAMS, (0.0, 0.0), (0.0, 0.0), k_at, TAU)
    M.recover_state(PARAMS, (0.0, 0.0), (0.0, 0.0), k_at - 1, TAU)      # one frame before: fine


def test_outputs_are_double_precision():
    x = np.array([[0.1, 0.2, 0.3, 0.4], [1e-8, 0.0, 0.3, 0.0]], dtype=np.float32)
    y = M.outputs(x)
    assert y.dtype == np.float64
    assert np.array_equal(y, M.outputs(x.astype(float)))
    assert np.array_equal(M.outputs([1, 2, 3, 4]), [-2.0, 3.0]) and M.outputs([1, 2, 3, 4]).dtype == np.float64


def test_continuous_matrices_at_t_f_name_both_times():
    with pytest.raises(M.ModelError, match=r"^t = 8\.2 s is not before t_f = 8\.2 s$"):
        M.continuous_matrices(PARAMS, 8.2)


def test_offset_system_errors_say_which_row():
    a, Y, lay, u = _random_problem(2)
    S = M.OffsetSystem(lay, Y, u, TAU)
    b = M.to_offset_form(a)
    r = S.residual(b)                     # a residual of the right length for the normal equations
    # t_f at the last frame: the modeling errors (up to frame k-1) are fine, the z row is not
    b[M.I_TF] = lay.frames[-1] * TAU
    with pytest.raises(M.ModelError, match=r"^a z residual involves a frame at or after t_f$"):
        S.residual(b)
    b[M.I_TF] = (lay.frames[lay.pos[-1]] - 1) * TAU
    with pytest.raises(M.ModelError, match=r"^a modeling error involves a frame at or after t_f$"):
        S.normal_equations(b, r)


def test_offset_system_jacobian_with_a_z_weight():
    # the z rows' weight enters as a divisor (w_z = 2 here; 1 would hide a product)
    a, Y, lay, u = _random_problem(4)
    b = M.to_offset_form(a)
    w = (1e-3, 9e-4, 2.0)
    S = M.OffsetSystem(lay, Y, u, TAU, w)
    J0 = M.jacobian_a(b, Y, lay, u, TAU, w, offsets=True)
    r0 = M.residuals(b, Y, lay, u, TAU, w, offsets=True)
    np.testing.assert_allclose(S.residual(b), r0, rtol=1e-12, atol=1e-12)
    H, g = S.normal_equations(b, r0)
    H0, g0 = J0.T @ J0, J0.T @ r0
    np.testing.assert_allclose(H, H0, rtol=1e-10, atol=1e-12 * np.abs(H0).max())
    np.testing.assert_allclose(g, g0, rtol=1e-10, atol=1e-12 * np.abs(g0).max())


def test_linear_form_of_no_frames_is_empty():
    lay = M.build_layout([])
    Q, r = M.linear_form(PARAMS, lay, np.zeros(0), TAU)
    assert Q.shape == (0, 0) and r.shape == (0,)


def test_layout_rejects_a_wrong_observability_index_by_name():
    with pytest.raises(M.ModelError, match=r"^this model's observability index is 2, not 3$"):
        M.build_layout(np.arange(5), observability_index=3)


@pytest.mark.parametrize("frames", [[5, 3], [4, 4], [1, 2, 2]])
def test_layout_rejects_frames_out_of_order(frames):
    with pytest.raises(M.ModelError, match=r"^frames must be strictly increasing$"):
        M.build_layout(frames)


def test_input_errors_word_for_word():
    a, Y, lay, u = _random_problem(6)
    k_last = int(lay.frames[lay.pos[-1]])
    # u(k-2) of the last modeling error is u_rad[k_last - 2]: k_last - 1 entries are enough
    M.residuals(a, Y, lay, u[:k_last - 1], TAU)
    with pytest.raises(M.ModelError, match=r"^u_rad does not cover every modeling error's u\(k-2\)$"):
        M.residuals(a, Y, lay, u[:k_last - 2], TAU)
    with pytest.raises(M.ModelError, match=r"^tau must be positive$"):
        M.residuals(a, Y, lay, u, 0.0)
    with pytest.raises(M.ModelError, match=r"^weights must be three finite positive numbers$"):
        M.residuals(a, Y, lay, u, TAU, (1.0, 0.0, 1.0))
    bad = a.copy()
    bad[M.I_TF] = 0.3
    with pytest.raises(M.ModelError, match=r"^a modeling error involves a frame at or after t_f$"):
        M.residuals(bad, Y, lay, u, TAU)


def test_z_row_after_t_f_is_rejected():
    # t_f half a frame before the last frame: every modeling error (up to its frame k - 1)
    # is before t_f, the last z row is not
    a, Y, lay, u = _random_problem(6)
    a[M.I_TF] = (lay.frames[-1] - 0.5) * TAU
    assert lay.frames[lay.pos[-1]] == lay.frames[-1]
    with pytest.raises(M.ModelError, match=r"^a z residual involves a frame at or after t_f$"):
        M.residuals(a, Y, lay, u, TAU)
    # frames with no modeling error at all: only the z rows, checked all the same
    lay3 = M.build_layout([0, 5, 10])
    Y3 = np.column_stack([np.zeros(3), np.zeros(3), np.full(3, 100.0)])
    a3 = PARAMS.as_array()
    a3[M.I_TF] = 9.5 * TAU
    with pytest.raises(M.ModelError, match=r"^a z residual involves a frame at or after t_f$"):
        M.residuals(a3, Y3, lay3, np.zeros(11), TAU)


@pytest.mark.parametrize("offsets", [False, True])
def test_jacobian_without_modeling_errors_is_the_z_rows(offsets):
    lay = M.build_layout([0, 5, 10])                  # no three consecutive frames: m = 0
    Y = np.column_stack([np.zeros(3), np.zeros(3), np.full(3, 100.0)])
    a = PARAMS.as_array()
    J = M.jacobian_a(a, Y, lay, np.zeros(11), TAU, (1.0, 1.0, 2.0), offsets=offsets)
    dt = a[M.I_TF] - lay.frames * TAU
    want = np.zeros((3, 10))
    want[:, M.I_TF] = -a[M.I_CW] / dt**2 / 2.0
    want[:, M.I_CW] = 1.0 / dt / 2.0
    np.testing.assert_allclose(J, want, rtol=1e-14, atol=0)


def test_linear_form_with_a_z_weight():
    a, Y, lay, u = _random_problem(7)
    w = (1e-3, 2e-3, 2.0)                             # w_z = 2: a product would show
    Q, r = M.linear_form(a, lay, u, TAU, w)
    res = M.residuals(a, Y, lay, u, TAU, w)
    np.testing.assert_allclose(Q @ Y.ravel() - r, res, rtol=0, atol=1e-9 * max(1, np.abs(res).max()))
