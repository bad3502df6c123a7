"""What every command module shares: the default job, the usage error (exit 2)."""

from __future__ import annotations

from fswgen.verification.modules import ModuleInputError as RunInputError  # noqa: F401 (exit 2, one line)
from fswgen.reference.input_error import InputError

DEFAULT_JOB = "fig7_constant"


class UsageError(InputError):
    """Bad input that is not a job-file error; str() is the message."""
