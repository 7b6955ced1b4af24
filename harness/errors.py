"""The harness's exception tree.

Every exception subclasses a built-in so that callers can catch either the
specific harness error or the familiar built-in category.
"""


class HarnessError(Exception):
    """Base of every error the harness raises on purpose."""


class ScenarioError(HarnessError, ValueError):
    """A scenario or sweep file is malformed or holds an impossible value.

    ``problems`` lists one human-readable line per problem, each naming the
    key path and the offending value.
    """

    def __init__(self, problems):
        if isinstance(problems, str):
            problems = [problems]
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


class PlantError(HarnessError, RuntimeError):
    """The flight dynamics failed (a False return, a non-finite state)."""


class SolverError(HarnessError, ArithmeticError):
    """A numerical solver did not return a usable solution."""

    def __init__(self, message, status=None):
        super().__init__(message)
        self.status = status


class NotFiniteError(SolverError):
    """A solver input or output held NaN or inf."""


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
