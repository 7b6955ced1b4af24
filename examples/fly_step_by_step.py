"""Fly a shipped scenario a frame at a time from your own loop (the stepping API).

Run: .venv/bin/python examples/fly_step_by_step.py
"""

import harness

flight = harness.Flight(harness.load_scenario("smoke"))
seen, truth = flight.reset(seed=0)
while not flight.done:
    # seen: what the camera, detector and estimator give; truth: the plant's, kept apart
    seen, truth = flight.step()          # the scenario's own pilot; step(elevator_deg=u) flies yours
print(f"{flight.outcome} after {seen.k + 1} frames; touchdown sink "
      f"{flight.result().summary['touchdown_sink_mps']:.2f} m/s")
