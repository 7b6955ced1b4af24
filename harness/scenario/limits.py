"""Bounds on what a scenario, a sweep or an input file may ask for.

Every bound here is checked by validation before anything runs, so a small
hostile file ends in a few seconds and a few hundred MB with exit 2 and one
line, instead of hours, gigabytes or a traceback. The README's "Faults and bad
input" section lists them; change them here only.
"""

#: largest scenario, sweep or aircraft file read [bytes] (1 MiB)
MAX_INPUT_BYTES = 1 << 20
#: largest summary.json read back by ``compare`` and ``--resume`` [bytes]
MAX_SUMMARY_BYTES = 16 << 20
#: deepest nesting of YAML mappings and sequences
MAX_YAML_DEPTH = 50
#: most values one YAML document may expand to, aliases counted at every use
MAX_YAML_NODES = 100_000
#: longest integer literal in YAML [characters] (Python refuses > 4300 digits)
MAX_INT_CHARS = 100
#: largest integer a scenario value may hold (magnitude)
MAX_INT_MAGNITUDE = 10**18
#: longest string value and longest key in a scenario [characters]
MAX_STRING_CHARS = 1024
MAX_KEY_CHARS = 100
#: longest list in a scenario (gusts, excitation steps, ...)
MAX_LIST_ITEMS = 10_000
#: a scenario name: letters, digits, '.', '_', '-', not starting with '.'
MAX_NAME_CHARS = 100
NAME_PATTERN = r"[A-Za-z0-9_-][A-Za-z0-9._-]*"
#: a sweep name: the same, shorter, since run names are ``<sweep>-p0000-<hash8>``
MAX_SWEEP_NAME_CHARS = 80
#: physics steps per camera frame: (1 / camera.fps) / sim.dt_s
MAX_STEPS_PER_FRAME = 100
#: physics steps per run: stop.max_time_s / sim.dt_s
MAX_PHYSICS_STEPS = 1_000_000
#: camera frames per run: stop.max_time_s * camera.fps
MAX_FRAMES = 200_000
#: sweep points, counted before they are expanded (``harness sweep --max-points`` raises it)
MAX_SWEEP_POINTS = 10_000
#: characters of a value quoted in an error message (longer ones end in '...')
MAX_VALUE_CHARS = 80
