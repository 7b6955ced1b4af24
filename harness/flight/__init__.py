"""One flight: the closed loop, its supervisor (phases and outcomes), the recorders and metrics,
and the runner that builds a scenario's components, flies them and writes the run folder."""
