"""Details of harness.estimation.model the cross-checks of test_model.py leave open (issue #19).

Each test here was written against a surviving mutant (tests/MUTANTS.md): the
cost's weights and offset form, error messages, float64 evaluation of
single-precision inputs, the layout's edge cases.
"""

from __future__ import annotations

import numpy as np
import pytest

from harness.estimation import model as M

from tests.test_model import PARAMS, TAU, _random_problem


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
    rng = np.random.default_rng(9)
    y0, y1 = rng.normal(0, 0.05, 2).astype(np.float32), rng.normal(0, 0.05, 2).astype(np.float32)
    got = M.recover_state(PARAMS, y0, y1, 10, TAU)
    want = M.recover_state(PARAMS, y0.astype(float), y1.astype(float), 10, TAU)
    assert got.dtype == np.float64 and np.array_equal(got, want)


def test_recover_state_at_or_after_t_f_says_so():
    k_at = round(PARAMS.t_f / TAU)
    with pytest.raises(M.ModelError, match=r"^frame k_prev is not before t_f$"):
        M.recover_state(PARAMS, (0.0, 0.0), (0.0, 0.0), k_at, TAU)
    M.recover_state(PARAMS, (0.0, 0.0), (0.0, 0.0), k_at - 1, TAU)      # one frame before: fine
