"""The one table of the interpreter's built-ins: every predefined RAPID name it implements.

Each library module (``lib_*.py``, one per topic) declares its names with ``builtin(...)``, one
call per name, saying what the name is (``kind``), its parameters in the notation of ABB's
manuals, its result type, the code generator the compiler calls, and the errnums it can raise.
The compiler looks names up here (``routines()``); ``abb_names`` marks nothing by hand: what is
implemented is what this table holds (``implemented()``), and tests/rapid/test_abb_names.py
checks it against ABB's names. DESIGN.md, "Built-ins", and docs/development.md, "Add a RAPID
built-in".
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

from . import errors as E
from . import rtypes as T
from .symbols import RSig, parse_params

KINDS = ("instruction", "function", "type", "data", "errnum")


@dataclass(frozen=True)
class Builtin:
    """One predefined name.

    name       ABB's spelling (looked up in any case)
    kind       instruction | function | type | data | errnum
    params     instruction / function: the parameters (``symbols.parse_params``)
    returns    function: the result type
    code       instruction / function: ``code(c, ctx, node, sig, bound)`` -> Python code (a list of
               lines for an instruction, a ``CE`` for a function); ``calls`` has the usual ones
    errors     the errnums (``ERR_...``) a call can raise, for ERROR handlers to expect
    irc5_only  not available on target s4c
    value      data: (type, value); type: the run-time class of a non-value type (a fresh
               variable's value), the name of the type it is an alias of, or a record's
               components [(name, type), ...]
    """
    name: str
    kind: str
    params: str = ""
    returns: Optional[str] = None
    code: Optional[Callable] = None
    errors: tuple = ()
    irc5_only: bool = False
    value: object = None


_TABLE: dict = {kind: {} for kind in KINDS}   # kind -> lower name -> Builtin
_ROUTINES: dict = {}                          # the compiler's view, made once (routines())
OPAQUE_CLASSES: dict = {}                     # non-value type -> class of a fresh variable's value


def builtin(name: str, kind: str, params: str = "", *, returns: Optional[str] = None,
            code: Optional[Callable] = None, errors=(), irc5_only: bool = False, value=None) -> Builtin:
    """Declare the built-in ``name`` (see Builtin); returns the declaration."""
    if kind not in KINDS:
        raise ValueError(f"{name}: kind must be one of {', '.join(KINDS)}, not {kind!r}")
    key = name.lower()
    if key in _TABLE[kind]:
        raise ValueError(f"built-in {kind} {name} declared twice")
    if kind in ("instruction", "function") and code is None:
        raise ValueError(f"{name}: an {kind} needs its code generator")
    if kind == "function" and returns is None:
        raise ValueError(f"{name}: a function needs its result type")
    b = Builtin(name, kind, params, returns, code, tuple(errors), irc5_only, value)
    for err in b.errors:
        _raised(err)
    if kind == "errnum":
        _raised(name)
    elif kind == "data":
        t, v = value
        T.PREDEFINED_CONST[key] = (t, T._f32(float(v)) if t == "num" else v)
    elif kind == "type":
        if isinstance(value, str):
            T.ALIASES[key] = value
        elif isinstance(value, list):
            T.RECORDS.setdefault(key, value)
            T.FIELD_INDEX.setdefault(key, {f: i for i, (f, _) in enumerate(value)})
        elif value is not None:
            T.OPAQUE.add(key)
            OPAQUE_CLASSES[key] = value
    _TABLE[kind][key] = b
    _ROUTINES.clear()
    return b


def _raised(name: str) -> None:
    """An errnum the interpreter raises; a name that is not ABB's gets a number of its own."""
    if not name.startswith("ERR_"):
        raise ValueError(f"{name}: an errnum's name starts with ERR_")
    if name not in E.ERR_NAMES:
        E.ERR_NAMES.append(name)
    if name not in E.ERRNUM:
        num = max(E.ERRNUM.values()) + 1.0
        E.ERRNUM[name] = num
        E.ERRNAME[num] = name


def declared(kind: str) -> dict:
    """lower name -> Builtin of one kind."""
    return dict(_TABLE[kind])


def routines() -> dict:
    """The built-in instructions and functions as the compiler sees them: lower name -> RSig."""
    if not _ROUTINES:
        for kind, rk in (("instruction", "PROC"), ("function", "FUNC")):
            for key, b in _TABLE[kind].items():
                _ROUTINES[key] = RSig(b.name, rk, parse_params(b.params), rettype=b.returns,
                                      builtin=b.code, irc5_only=b.irc5_only)
    return dict(_ROUTINES)


def implemented(kind: str) -> set:
    """The lower-case names of one kind (abb_names' kinds) this interpreter implements: the
    declared built-ins, and the language's own types, data and errnums (rtypes, errors)."""
    names = set(_TABLE[kind])
    if kind == "type":
        names |= set(T.ATOMIC) | set(T.ALIASES) | set(T.OPAQUE) | set(T.SIGNALS) | set(T.RECORDS) | {"switch"}
    elif kind == "data":
        names |= set(T.PREDEFINED) | set(T.PREDEFINED_CONST) | {"errno", "intno"}
    elif kind == "errnum":
        names |= {n.lower() for n in E.ERR_NAMES}
    return names
