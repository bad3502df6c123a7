"""Exceptions of the RAPID reference interpreter and the ERR_* error numbers."""
from __future__ import annotations

from . import abb_names as _abb
from ..input_error import InputError


class RapidError(Exception):
    """Base of every error this package reports; str() is always one line."""


class RapidSyntaxError(RapidError, InputError):
    """Load-time error: the text is not RAPID. str(): ``FILE:LINE:COL: syntax error: ...``."""

    kind = "syntax error"

    def __init__(self, filename: str, line: int, col: int, message: str):
        self.filename, self.line, self.col, self.message = filename, line, col, message
        super().__init__(f"{filename}:{line}:{col}: {self.kind}: {_one_line(message)}")


class RapidSemanticError(RapidSyntaxError):
    """Load-time error in well-formed RAPID (undeclared name, wrong arguments, ...)."""

    kind = "semantic error"


class InputTooLarge(RapidSyntaxError):
    """A program larger than the interpreter loads (characters, tokens, statements), refused before
    parsing so that the refusal is quick whatever the size."""

    kind = "too large"


class UnsupportedConstruct(RapidSyntaxError):
    """Valid (or plausible) RAPID that this interpreter does not execute."""

    kind = "unsupported"


class RapidRuntimeError(RapidError):
    """The program stopped on an error. str(): ``FILE:LINE: ERR_NAME: message``."""

    def __init__(self, filename: str, line: int, errname: str, message: str):
        self.filename, self.line, self.errname, self.message = filename, line, errname, message
        super().__init__(f"{filename}:{line}: {errname}: {_one_line(message)}")


def _one_line(s: str) -> str:
    return " ".join(str(s).split())


MAX_ECHO = 40   # characters of the program's own text (a literal) a message repeats


def cut(text: str, limit: int = MAX_ECHO) -> str:
    """The program's text as a message quotes it: at most ``limit`` characters, then how long it is
    (a 100,000-digit literal is not echoed in full)."""
    text = str(text)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


# Error numbers. The names are ABB's (RAPID errnum constants); the numeric values are this
# interpreter's own (unverified against ABB): programs compare ERRNO with the names, never with
# literal numbers, so only distinctness matters. ERR_BUSYLOOP is interpreter-specific.
ERR_NAMES = [
    "ERR_DIVZERO", "ERR_OUTOFBND", "ERR_INT_NOTVAL", "ERR_INT_MAXVAL", "ERR_STRTOOLNG",
    "ERR_FILEOPEN", "ERR_FILEACC", "ERR_FILNOTFND", "ERR_FNCNORET", "ERR_ARGVALERR",
    "ERR_NOTPRES", "ERR_ALRDYCNT", "ERR_CNTNOTVAR", "ERR_UNKINO", "ERR_EXCRTYMAX",
    "ERR_NUMOVERFLOW", "ERR_ILLDIM", "ERR_AO_LIM", "ERR_ILLQUAT", "ERR_BUSYLOOP",
    "ERR_WAIT_MAXTIME", "ERR_GO_LIM",
]
ERRNUM = {name: float(1000 + i) for i, name in enumerate(ERR_NAMES)}
# ABB's other errnums (abb_names.ERRNUMS): constants a program may compare ERRNO with (or RAISE);
# the interpreter itself never raises them.
for _i, _name in enumerate(sorted(_abb.ERRNUMS.values())):
    ERRNUM.setdefault(_name.upper(), float(2000 + _i))
ERRNAME = {v: k for k, v in ERRNUM.items()}


def errname(num: float) -> str:
    return ERRNAME.get(num, f"ERRNO {num:g}")


class RapidRunError(Exception):
    """A recoverable RAPID run-time error (goes to ERROR handlers with ERRNO = errno)."""

    __slots__ = ("errno", "message")

    def __init__(self, errno: float, message: str = ""):
        self.errno = errno
        self.message = message
        super().__init__(errno, message)


class FatalError(Exception):
    """A non-recoverable stop (error escaping a TRAP, interrupt without trap, limits)."""

    def __init__(self, errname_: str, message: str, tb_exc: BaseException | None = None):
        self.errname = errname_
        self.message = message
        self.tb_exc = tb_exc   # exception whose traceback locates the RAPID line
        super().__init__(errname_, message)


class StopProgram(Exception):
    """Normal end requested by Stop / EXIT / the simulated time limit."""

    def __init__(self, reason: str):
        self.reason = reason
        super().__init__(reason)


def sys_error(e: RapidRunError, why: str) -> FatalError:
    """The system error handler: the run stops with the error ``e`` (located at e's line)."""
    msg = e.message or "error"
    return FatalError(errname(e.errno), f"{msg} ({why})" if why else msg, e)


def run_error(name: str, message: str = "") -> RapidRunError:
    return RapidRunError(ERRNUM[name], message)
