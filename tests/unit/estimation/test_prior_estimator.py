"""The ``prior`` estimator: the aircraft's offline model held, only the approach's geometry
(t_f, C_w) fitted to the interval centres. Cross-checked against the linear plant's own t_f and
C_w on a synthetic flight whose dynamics are the prior's."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

import harness.estimation.estimator as E
from estimator_data import DYN, _iv, make_data

DYNAMIC = ("C_v_to_v", "C_v_to_q", "C_theta_to_v", "theta_0", "C_theta_to_q", "C_q_to_q", "C_de_to_q", "delta_0")


def _prior_estimator(d, prior, **settings):
    est = E.PriorEstimator(**settings)
    est.reset(SimpleNamespace(frame_period_s=d["tau"], estimator_start_s=2.0,
                              aircraft=SimpleNamespace(linear_model=prior)))
    return est


def _fly(est, d, fit_every=1):
    out = []
    for k in range(len(d["Y"])):
        iv = None if d["missing"][k] else _iv(d, k)
        out.append(est.step(k, iv, d["u"][k - 1] if k else 0.0, fit=k % fit_every == 0))
    return out


@pytest.mark.parametrize("seed, drop", [(0, 0.0), (3, 0.1)])
def test_the_dynamics_stay_the_prior_and_the_geometry_is_fitted(seed, drop):
    d = make_data(T_s=6.0, seed=seed, drop=drop)
    truth = d["truth"]
    # a prior that is the flight's own dynamics, with a wrong geometry (as an aircraft file holds)
    prior = dataclasses.replace(truth, t_f=3.0, C_w=100.0)
    last = [e for e in _fly(_prior_estimator(d, prior), d) if e.ok][-1]
    for key in DYNAMIC:
        assert getattr(last.params, key) == pytest.approx(getattr(prior, key), rel=1e-12), key
    # one pixel of quantization in z over 4 s: t_f to 1 %, C_w to 2 % of the plant's own
    assert last.params.t_f == pytest.approx(truth.t_f, rel=0.01)
    assert last.params.C_w == pytest.approx(truth.C_w, rel=0.02)
    assert last.iterations == 1 and "a:ok" in last.status


def test_a_wrong_prior_is_held_whatever_the_data_say():
    d = make_data(T_s=5.0, seed=1)
    prior = dataclasses.replace(DYN, C_de_to_q=-5.0, C_v_to_v=3.0)
    est = _prior_estimator(d, prior)
    last = [e for e in _fly(est, d) if e.ok][-1]
    assert (last.params.C_de_to_q, last.params.C_v_to_v) == (-5.0, 3.0)
    # the basic estimator on the same frames moves them
    basic = E.standalone("basic", d["tau"])
    fitted = [e for e in _fly(basic, d) if e.ok][-1]
    assert abs(fitted.params.C_de_to_q - (-5.0)) > 1.0


def test_on_its_own_clock_it_fits_only_when_asked():
    d = make_data(T_s=4.0, seed=0)
    out = _fly(_prior_estimator(d, d["truth"]), d, fit_every=5)
    assert all(not e.ok for k, e in enumerate(out) if k % 5)
    assert all(e.ok for k, e in enumerate(out) if k % 5 == 0 and k >= 100)


def test_a_run_without_an_aircraft_model_is_refused():
    with pytest.raises(E.EstimatorInputError, match="linear_model"):
        E.PriorEstimator().reset(SimpleNamespace(frame_period_s=0.02, estimator_start_s=2.0,
                                                 aircraft=SimpleNamespace(linear_model=None)))
