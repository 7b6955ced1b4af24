"""The open-loop excitation: the fixed steps and the seeded random draw (excitation.random)."""

from __future__ import annotations

import numpy as np
import pytest

import harness
from harness.errors import ScenarioError, SettingsError
from harness.scenario.procedure import ExcitationConfig, RandomExcitation

RANDOM = ExcitationConfig(random=RandomExcitation(enabled=True))


def test_default_is_the_fixed_sequence():
    ex = ExcitationConfig()
    assert ex.for_seed(3) is ex
    assert [ex.elevator_deg_at(t) for t in (0.0, 0.6, 1.2, 1.8, 2.4, 5.0)] == [4.0, 0.0, 3.0, -1.0, 1.0, 1.0]


def test_random_steps_are_reproducible_from_the_seed_and_differ_between_seeds():
    a, b, c = RANDOM.for_seed(7), RANDOM.for_seed(7), RANDOM.for_seed(8)
    assert a == b and a.steps != c.steps
    assert not a.random.enabled  # the draw is plain steps from then on


@pytest.mark.parametrize("seed", range(200))
def test_random_steps_lie_in_their_stated_ranges(seed):
    r = RANDOM.random
    steps = RANDOM.for_seed(seed).steps
    assert len(steps) == r.n_steps and steps[0].t_s == 0.0
    durations = np.diff([s.t_s for s in steps])
    assert np.all((durations >= r.duration_min_s) & (durations <= r.duration_max_s))
    assert r.first_min_deg <= steps[0].elevator_deg <= r.first_max_deg
    assert all(r.elevator_min_deg <= s.elevator_deg <= r.elevator_max_deg for s in steps[1:])


def test_random_ranges_are_checked():
    with pytest.raises(SettingsError, match="duration_min_s"):
        RandomExcitation(duration_min_s=1.0, duration_max_s=0.5)
    with pytest.raises(ScenarioError, match="excitation.random"):
        harness.load_scenario("smoke-paper-mpc", overrides={"excitation.random.enabled": True,
                                                  "excitation.random.elevator_max_deg": 13.0})


def test_a_run_flies_the_drawn_steps():
    """The linear plant's open-loop elevator column is the seed's draw, frame by frame."""
    s = harness.load_scenario("linear-headwind5", overrides={"excitation.random.enabled": True, "seed": 5,
                                                             "stop.max_time_s": 2.9})
    run = harness.run(s)
    ex = s.excitation.for_seed(5)
    ts = run.timeseries
    expected = [ex.elevator_deg_at(t) for t in ts["t"]]
    assert np.allclose(ts["elevator_deg"], expected, atol=1e-9)
    assert ex.steps != ExcitationConfig().steps
