"""harness: vision-only landing experiments after Sharon, Liberzon & Ma.

The Python API::

    import harness
    s = harness.load_scenario("headwind5", overrides={"wind.headwind_mps": 3})
    run = harness.run(s)                  # nothing written; out="folder" writes a run folder
    run.summary["outcome"], run.timeseries.head()
    again = harness.open_run("results/headwind5/...")

Components plug in by ``kind`` (see :mod:`harness.interfaces` and
:mod:`harness.registry`).
"""

from __future__ import annotations

from harness._version import __version__

__all__ = ["__version__", "load_scenario", "run", "run_sweep", "open_run", "Flight", "Seen", "Scenario", "RunResult",
           "Observation", "RunContext", "register"]


def load_scenario(name_or_path, overrides=None, *, plugins: bool = True):
    """A validated :class:`Scenario` from a shipped name (``"headwind5"``), a file or a mapping.

    A component section's ``kind`` may be a built-in name, a ``"module:Class"`` string, a
    class or an instance (``{"controller.kind": MyPilot}``); a class is checked against its
    role before it is constructed, an instance is flown as it is.

    Parameters
    ----------
    name_or_path : str, Path or mapping
        a mapping holds what a scenario file would (``{"extends": "headwind5", "seed": 3}``).
    overrides : mapping of key path -> value, or iterable of ``"key.path=value"``
        applied and validated like ``--set``.
    plugins : bool
        False refuses every component that is not built in, as ``--no-plugins`` does
        (a scenario that names a plug-in runs that plug-in's code).

    Raises
    ------
    harness.errors.ScenarioError
        one line per problem, naming the key and the value.
    """
    from harness.scenario.loader import load_scenario as _load

    from harness import registry

    if isinstance(overrides, dict):
        overrides = [(str(k).split("."), v) for k, v in overrides.items()]
    if not plugins:
        with registry.no_plugins():
            return _load(name_or_path, list(overrides or ()))
    return _load(name_or_path, list(overrides or ()))


def run(scenario, out=None, *, progress: bool = False, figures: bool = True, video: bool = False,
        realtime: bool = False):
    """Fly ``scenario``; write the usual run folder when ``out`` is a folder.

    ``realtime`` paces the loop against the wall clock at the camera's frame rate and reports
    deadline misses in ``summary["realtime"]`` (the results are the same either way).

    Returns
    -------
    RunResult
        ``summary`` (what summary.json holds) and ``timeseries`` (a pandas DataFrame).
    """
    from harness.flight.runner import execute, fly_scenario

    if out is None:
        return fly_scenario(scenario, progress=progress, realtime=realtime)
    return execute(scenario, out, progress=progress, video=video, figures=figures, realtime=realtime)


def run_sweep(sweep, out, *, workers: int = 1, progress: bool = False, set=(), where=()):
    """Fly a sweep file (a path or a shipped sweep's name, ``"smoke"``) into the folder ``out``.

    ``set`` and ``where`` (``"key.path=value"`` texts) are ``harness sweep --set`` and
    ``--where``: an override every point takes and a filter of the points flown, neither
    changing the points, their seeds or their run ids (the arms of a paired comparison).

    Returns
    -------
    SweepResult
        ``table`` (a pandas DataFrame: summary.csv, one row per run, every swept value and
        summary metric as columns), ``rows``, ``n_ok``, ``n_failed``, ``out_dir``.
    """
    from harness.scenario.loader import sweep_path
    from harness.sweep.execute import plan_sweep, sweep as _sweep

    plan = plan_sweep(sweep_path(sweep), set_texts=tuple(set), where_texts=tuple(where))
    return _sweep(plan, out, workers=workers, progress=progress)


def open_run(folder):
    """Read a run folder back into a :class:`RunResult`."""
    from harness.flight.runner import open_run as _open

    return _open(folder)


def __getattr__(name):
    # the types are imported on first use, so `import harness` stays light
    if name == "Scenario":
        from harness.scenario.sections import Scenario
        return Scenario
    if name in ("RunResult", "Flight", "Seen"):
        from harness.flight import runner
        return getattr(runner, name)
    if name in ("Observation", "RunContext"):
        from harness import interfaces
        return getattr(interfaces, name)
    if name == "register":
        from harness.registry import register
        return register
    raise AttributeError(f"module 'harness' has no attribute {name!r}")
