"""The harness as a Gymnasium environment (the optional ``gym`` extra: ``pip install -e '.[gym]'``).

Importing this package registers ``harness/Landing-v0``::

    import gymnasium
    import harness.envs  # noqa: F401  (registers the environment)
    env = gymnasium.make("harness/Landing-v0", scenario="headwind5", observation="intervals")

or, without the import, ``gymnasium.make("harness.envs:harness/Landing-v0", ...)``.
See :mod:`harness.envs.landing` for the spaces, the reward, termination and seeding.
"""

from __future__ import annotations

try:
    import gymnasium
except ImportError as exc:   # the optional extra is missing: say how to get it
    raise ImportError("harness.envs needs gymnasium: pip install -e '.[gym]' "
                      "(or pip install 'gymnasium>=1.0')") from exc

ENV_ID = "harness/Landing-v0"

if ENV_ID not in gymnasium.registry:
    # no TimeLimit: the scenario's stop.max_time_s ends every episode (truncated, outcome timeout)
    gymnasium.register(ENV_ID, entry_point="harness.envs.landing:LandingEnv")
