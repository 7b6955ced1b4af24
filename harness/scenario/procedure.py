"""The flight procedure a scenario declares: the open-loop elevator excitation (§VII) and when a
run ends (``excitation.*``, ``stop.*``). The supervisor (:mod:`harness.flight.supervisor`) flies
by them; the scenario declares them, so they live beside the scenario's other sections."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from harness.settings import Settings, setting

#: tolerance of time comparisons [s] (frame times are multiples of tau)
T_EPS = 1e-9


@dataclass(frozen=True)
class ExcitationStep(Settings):
    t_s: float = setting(doc="time the step starts", unit="s", lo=0)
    elevator_deg: float = setting(doc="elevator from trim from then on", unit="deg")


def _default_steps() -> tuple[ExcitationStep, ...]:
    # Starting level at alpha = 0, below the glide's trim alpha, the c172p
    # pitches up by itself (about 5 deg in 0.5 s at zero deflection), which would
    # push the runway's beginning out of the bottom of a 24-deg-tall image. The
    # sequence therefore opens nose down, then alternates about trim.
    return (ExcitationStep(0.0, 4.0), ExcitationStep(0.6, 0.0), ExcitationStep(1.2, 3.0),
            ExcitationStep(1.8, -1.0), ExcitationStep(2.4, 1.0))


#: salt of the random excitation's generator (its stream differs from the faults' of the same seed)
_RANDOM_EXCITATION_SALT = 0x45584349


@dataclass(frozen=True)
class RandomExcitation(Settings):
    """A seeded random step sequence (the paper's "several step functions"):
    ``n_steps`` steps from t = 0, each lasting a duration drawn uniformly from
    ``[duration_min_s, duration_max_s]``, the first at an elevator drawn from
    ``[first_min_deg, first_max_deg]`` (nose down: started level, the c172p
    pitches up by itself), the others from ``[elevator_min_deg,
    elevator_max_deg]``; the last value holds until the controller engages.
    The draw depends on the scenario's ``seed`` only."""

    enabled: bool = setting(False, doc="draw the steps from the seed (replaces excitation.steps)")
    n_steps: int = setting(5, lo=1, hi=100, doc="number of steps")
    duration_min_s: float = setting(0.4, unit="s", lo=0, lo_open=True, hi=60, doc="shortest step")
    duration_max_s: float = setting(0.8, unit="s", lo=0, lo_open=True, hi=60, doc="longest step")
    first_min_deg: float = setting(3.0, unit="deg", lo=-30, hi=30, doc="first step's elevator, lower end")
    first_max_deg: float = setting(5.0, unit="deg", lo=-30, hi=30, doc="first step's elevator, upper end")
    elevator_min_deg: float = setting(-2.0, unit="deg", lo=-30, hi=30, doc="later steps' elevator, lower end")
    elevator_max_deg: float = setting(4.0, unit="deg", lo=-30, hi=30, doc="later steps' elevator, upper end")

    def problems(self) -> list[str]:
        out = []
        for lo, hi in (("duration_min_s", "duration_max_s"), ("first_min_deg", "first_max_deg"),
                       ("elevator_min_deg", "elevator_max_deg")):
            if getattr(self, lo) > getattr(self, hi):
                out.append(f"{lo}: {getattr(self, lo)!r} is above {hi} = {getattr(self, hi)!r}")
        return out

    @property
    def largest_deg(self) -> float:
        """The largest elevator magnitude a draw can give [deg]."""
        return max(abs(self.first_min_deg), abs(self.first_max_deg),
                   abs(self.elevator_min_deg), abs(self.elevator_max_deg))

    def draw(self, seed: int) -> tuple[ExcitationStep, ...]:
        """The steps of seed ``seed`` (the same seed, the same steps)."""
        import numpy as np

        rng = np.random.default_rng([int(seed), _RANDOM_EXCITATION_SALT])
        durations = rng.uniform(self.duration_min_s, self.duration_max_s, self.n_steps)
        values = np.concatenate((rng.uniform(self.first_min_deg, self.first_max_deg, 1),
                                 rng.uniform(self.elevator_min_deg, self.elevator_max_deg, self.n_steps - 1)))
        starts = np.concatenate(([0.0], np.cumsum(durations)[:-1]))
        return tuple(ExcitationStep(float(t), float(v)) for t, v in zip(starts, values))


@dataclass(frozen=True)
class ExcitationConfig(Settings):
    """Open-loop elevator step sequence (§VII): the elevator takes each
    step's value from its time on, until the controller engages."""

    steps: tuple[ExcitationStep, ...] = setting(
        factory=_default_steps, unit="s, deg",
        doc="open-loop elevator steps from trim: list of {t_s, elevator_deg}")
    amplitude_scale: float = setting(1.0, lo=0, hi=10, doc="multiplies every step")
    random: RandomExcitation = setting(factory=RandomExcitation, doc="seeded random steps")

    def problems(self) -> list[str]:
        times = [step.t_s for step in self.steps]
        if any(b < a for a, b in zip(times, times[1:])):
            return [f"steps: times must be non-decreasing, got {times}"]
        return []

    def for_seed(self, seed: int) -> "ExcitationConfig":
        """The sequence a run of seed ``seed`` flies: ``steps``, or with ``random.enabled``
        the random draw (as plain steps, ``random`` off)."""
        if not self.random.enabled:
            return self
        return dataclasses.replace(self, steps=self.random.draw(seed), random=RandomExcitation())

    def elevator_deg_at(self, t_s: float) -> float:
        value = 0.0
        for step in self.steps:
            if t_s + T_EPS >= step.t_s:
                value = step.elevator_deg
        return value * self.amplitude_scale


@dataclass(frozen=True)
class StopConfig(Settings):
    """When a run ends and what its end is called."""

    max_time_s: float = setting(60.0, unit="s", lo=0, lo_open=True, hi=3600, doc="time limit (outcome timeout)")
    ground_time_s: float = setting(0.2, unit="s", lo=0, hi=60, doc="keep simulating after the first gear contact")
    # The paper's controller has no flare, so it meets the ground at the
    # slope's own sink rate (ground speed / 9: 3.4 m/s in a 5 m/s headwind, 4
    # m/s in calm air), above the 2.6 m/s FAR-23 limit for the c172's wing
    # loading; such contacts are reported as hard_landing, and crash is kept for
    # contacts well beyond it or a structure touching the ground.
    crash_sink_mps: float = setting(5.0, unit="m/s", lo=0, lo_open=True,
                                    doc="contact with a larger sink rate is a crash")
    hard_landing_sink_mps: float = setting(2.6, unit="m/s", lo=0, lo_open=True,
                                           doc="contacts above this sink rate are flagged hard_landing")
    lost_frames: int = setting(50, unit="frames", lo=1,
                               doc="end (lost_runway) after this many frames without detection under the controller")
    min_height_m: float = setting(-1.0, unit="m", doc="the CG below this height without gear contact is a crash")
    # the lateral touchdown box (after the logic of FAA AC 120-28D's): on the runway with a margin,
    # aligned with it, wings level, no side load on the gear
    edge_margin_m: float = setting(1.5, unit="m", lo=0, hi=50, doc=(
        "the outboard main wheel at least this far inside the runway's edge at first contact (else "
        "runway_excursion)"))
    max_contact_heading_deg: float = setting(5.0, unit="deg", lo=0, lo_open=True, hi=90, doc=(
        "the nose within this angle of the runway axis at first contact (else side_load)"))
    max_contact_drift_mps: float = setting(1.0, unit="m/s", lo=0, lo_open=True, hi=20, doc=(
        "sideways drift of the gear (ground velocity across the nose) at most this at first contact "
        "(else side_load)"))
    max_contact_bank_deg: float = setting(5.0, unit="deg", lo=0, lo_open=True, hi=90, doc=(
        "bank within this angle at first contact (else banked_contact)"))
