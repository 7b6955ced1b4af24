"""The harness's exception tree.

Every exception subclasses a built-in so that callers can catch either the
specific harness error or the familiar built-in category::

    HarnessError (Exception)
    ├── ConfigError (ValueError)        bad input: the CLI exits 2, one line per problem
    │   ├── ScenarioError               a scenario or sweep file
    │   └── SettingsError               a component's settings (also when built in Python)
    │   └── OutputPathError             an unusable --out
    ├── PluginError (ImportError)       a ``kind: "module:Class"`` that cannot be imported
    ├── FolderInUseError (FileExistsError)  a run or sweep folder another process holds
    ├── StorageError (OSError)          a write failed (disk full): exit 1, one line
    └── PlantError (RuntimeError)       the flight dynamics failed
"""


class HarnessError(Exception):
    """Base of every error the harness raises on purpose."""


class ConfigError(HarnessError, ValueError):
    """Input that cannot be run.

    ``problems`` lists one human-readable line per problem, each naming the
    key path and the offending value.
    """

    def __init__(self, problems):
        if isinstance(problems, str):
            problems = [problems]
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


class ScenarioError(ConfigError):
    """A scenario or sweep file is malformed or holds an impossible value."""


class SettingsError(ConfigError):
    """A component's settings break their declared bounds (keys relative to the section)."""


class PluginError(HarnessError, ImportError):
    """A component named as ``"package.module:ClassName"`` cannot be imported or used."""


class PlantError(HarnessError, RuntimeError):
    """The flight dynamics failed (a False return, a non-finite state)."""


class OutputPathError(ScenarioError):
    """An output path (``--out``) that cannot be used: not a folder, under a
    file, not writable. Bad input (exit 2), reported before anything runs."""


class FolderInUseError(HarnessError, FileExistsError):
    """A run or sweep folder claimed or locked by another process (exit 2)."""


class StorageError(HarnessError, OSError):
    """Writing a result file failed (disk full, I/O error): an environment
    failure (exit 1), one line naming the path; nothing partial is left under
    the file's real name."""

    def __init__(self, message, path=None, errno=None):
        super().__init__(errno, message, None if path is None else str(path))
        self.message = message

    def __str__(self):
        return self.message
