"""The one base of every bad-input error of fswgen: the command line exits 2 on it.

A leaf module in fswgen.reference so that both layers may raise it (fswgen.reference never imports the
generator). An InputError's str() is the whole message for the user: one line naming the file and the key
or line; the command line prints it after "fswgen: " and exits 2, never with a traceback.
"""

from __future__ import annotations

__all__ = ["InputError", "EXIT_CODE"]

#: the exit code of bad input (0 success, 1 a check failed)
EXIT_CODE = 2


class InputError(ValueError):
    """Bad input the user can fix (a job file, a module, a log, an option); str() is one line.

    A ValueError, as every bad-input error of fswgen was before it had a common base: callers that catch
    ValueError around a parse keep catching it."""
