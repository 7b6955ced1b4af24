"""summary.json reads from what flew and how it ended down to the timing and provenance."""

from __future__ import annotations

import json

from harness.flight.runner import SUMMARY_ORDER, summary_json


def test_keys_come_grouped_with_the_outcome_first_and_nested_keys_sorted():
    summary = {"provenance": {"b": 1, "a": 2}, "wall_s": 1.0, "zeta_new_key": 3, "outcome": "landed",
               "scenario": "smoke", "fallbacks": {"z": 1, "a": 2}, "events": {"outcome": "landed"}}
    text = summary_json(summary)
    keys = list(json.loads(text))
    assert keys == ["scenario", "outcome", "fallbacks", "zeta_new_key", "events", "wall_s", "provenance"]
    assert list(json.loads(text)["fallbacks"]) == ["a", "z"]
    assert summary_json(dict(reversed(list(summary.items())))) == text      # the order set does not matter


def test_every_group_names_each_key_once():
    placed = [k for group in SUMMARY_ORDER for k in group]
    assert len(placed) == len(set(placed))
