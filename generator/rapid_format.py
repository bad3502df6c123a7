"""RAPID lexical rules for generated code: numbers, identifiers, strings.

* :func:`rapid_num` is THE number formatter (the templates' ``num`` filter):
  the shortest positional decimal that reads back as the same float32, at
  most 9 significant digits, no exponent, no locale, ``-0`` written ``0``.
* :func:`check_identifier` / :func:`scan_identifiers`: letter first, then
  letters, digits, ``_``; at most 32 characters on IRC5 and 16 on S4C; no
  reserved word; declared names unique ignoring case and not shadowing a
  predefined type or routine.
* :func:`rapid_string`: a string literal with ``""`` and ``\\\\`` escapes, at
  most 80 characters, printable ASCII only.

A base module (beside fswgen.files): the job's load checks and the renderer both hold names and numbers to
these rules, so it sits below both.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

__all__ = [
    "RapidFormatError",
    "DuplicateNameError",
    "TARGETS",
    "RESERVED",
    "PREDEFINED",
    "rapid_num",
    "rapid_string",
    "check_identifier",
    "scan_identifiers",
    "MAX_STRING",
]


class RapidFormatError(ValueError):
    """A value or name that cannot be written as RAPID for the target."""


class DuplicateNameError(RapidFormatError):
    """A name declared twice (ignoring case); ``name`` is the second one."""

    def __init__(self, message: str, name: str):
        super().__init__(message)
        self.name = name


@dataclass(frozen=True)
class Target:
    name: str
    max_identifier: int
    header: str  # text before MODULE ('' for none)
    forbidden: frozenset  # identifiers (lower case) the target does not have


TARGETS = {
    "irc5": Target("irc5", 32, "", frozenset()),
    # S4C/S4C+: no dnum (IRC5 only), no Min/Max (RobotWare 6.10+)
    "s4c": Target("s4c", 16, "%%%\n  VERSION:1\n  LANGUAGE:ENGLISH\n%%%\n\n", frozenset({"dnum", "min", "max"})),
}

MAX_STRING = 80  # characters of a RAPID string value

RESERVED = frozenset(
    """ALIAS AND BACKWARD CASE CONNECT CONST DEFAULT DIV DO ELSE ELSEIF ENDFOR ENDFUNC ENDIF ENDMODULE
    ENDPROC ENDRECORD ENDTEST ENDTRAP ENDWHILE ERROR EXIT FALSE FOR FROM FUNC GOTO IF INOUT LOCAL MOD
    MODULE NOSTEPIN NOT NOVIEW OR PERS PROC RAISE READONLY RECORD RETRY RETURN STEP SYSMODULE TASK TEST
    THEN TO TRAP TRUE TRYNEXT UNDO VAR VIEWONLY WHILE WITH XOR""".split()
)

# Predefined types, data and routines a declared name must not reuse (lower case).
PREDEFINED = frozenset(
    name.lower()
    for name in """num dnum bool string pos orient pose confdata extjoint robtarget jointtarget speeddata
    zonedata tooldata wobjdata loaddata intnum iodev clock corrdescr signalai signalao signaldi signaldo
    errnum Abs Sqrt Exp Pow Round Trunc Sin Cos Tan ASin ACos ATan ATan2 Min Max NumToStr StrLen
    Write Open Close TPWrite WaitTime MoveL MoveJ MoveC Offs CONNECT ITimer IDelete ISleep IWatch IDisable
    IEnable AInput SetAO CorrCon CorrWrite CorrDiscon CorrClear CDate CTime ClkReset ClkStart ClkRead
    ClkStop Stop EXIT tool0 wobj0 load0 fine z0 z1 z5 z10 v5 v10 v20 v50 v100 v200 v500 v1000
    ERRNO INTNO""".split()
)

_IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")


def rapid_num(x) -> str:
    """Shortest positional decimal that reads back as float32(x) (at most 9 significant digits).

    Refuses NaN, infinities, values that overflow float32 and nonzero values
    in the float32 subnormal range (a controller may flush them to zero).
    """
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise RapidFormatError(f"not a number: {x!r}")
    xf = float(x)
    if not math.isfinite(xf):
        raise RapidFormatError(f"not a finite number: {x!r}")
    with np.errstate(over="ignore"):
        v = np.float32(xf)
    if not np.isfinite(v):
        raise RapidFormatError(f"{xf!r} overflows float32")
    if v == 0:
        return "0"
    if abs(v) < np.finfo(np.float32).tiny:
        raise RapidFormatError(f"{xf!r} is in the float32 subnormal range")
    s = np.format_float_positional(v, unique=True, trim="-")
    digits = s.lstrip("-").replace(".", "").lstrip("0")
    if len(digits.rstrip("0")) > 9:  # cannot happen for float32; a guard against numpy changes
        raise RapidFormatError(f"{s} has more than 9 significant digits")
    return s


def rapid_string(text: str, what: str = "string") -> str:
    """``text`` as a RAPID string literal, quotes included.

    ``"`` is written ``""`` and ``\\`` is written ``\\\\``; the value must be
    printable ASCII and at most 80 characters (the escaped form is checked,
    which is the stricter of the two readings of the limit).
    """
    if not isinstance(text, str):
        raise RapidFormatError(f"{what}: not a string: {text!r}")
    for ch in text:
        if not (" " <= ch <= "~"):
            raise RapidFormatError(f"{what}: character {ch!r} is not printable ASCII")
    body = text.replace("\\", "\\\\").replace('"', '""')
    if len(body) > MAX_STRING:
        raise RapidFormatError(f"{what}: {len(body)} characters, RAPID strings hold at most {MAX_STRING}")
    return f'"{body}"'


def check_identifier(name: str, target: str = "irc5", what: str = "identifier", *, declared: bool = True) -> str:
    """Return ``name`` if it is a valid RAPID identifier for ``target``, else raise RapidFormatError.

    ``declared``: a name this module declares, which must not reuse a
    predefined name either (``tool0`` may be referenced, not declared).
    """
    t = TARGETS[target]
    if not isinstance(name, str) or not name:
        raise RapidFormatError(f"{what}: empty or not a string: {name!r}")
    if not _IDENT.match(name):
        if not name[0].isalpha() or not name[0].isascii():
            raise RapidFormatError(f"{what}: {name!r} must start with a letter")
        raise RapidFormatError(f"{what}: {name!r} may hold only letters, digits and _")
    if len(name) > t.max_identifier:
        raise RapidFormatError(
            f"{what}: {name!r} has {len(name)} characters, {target} allows at most {t.max_identifier}")
    if name.upper() in RESERVED:
        raise RapidFormatError(f"{what}: {name!r} is a RAPID reserved word")
    if name.lower() in t.forbidden:
        raise RapidFormatError(f"{what}: {name!r} does not exist on {target}")
    if declared and name.lower() in PREDEFINED:
        raise RapidFormatError(f"{what}: {name!r} is a predefined RAPID name")
    return name


# --------------------------------------------------------------------------- scanning rendered code
_TOKEN = re.compile(
    r'(?P<str>"(?:[^"\n]|"")*")'
    r"|(?P<com>![^\n]*)"
    r"|(?P<num>(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<word>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<other>[^\s])"
    r"|(?P<ws>\s+)"
)
_DECL_STORAGE = {"VAR", "PERS", "CONST"}
_DECL_ROUTINE = {"PROC", "FUNC", "TRAP", "MODULE"}


def scan_identifiers(code: str, target: str = "irc5") -> dict[str, str]:
    """Check every identifier in rendered RAPID ``code``; return {lower name: declared name}.

    Every word outside strings and comments must be a reserved word in upper
    case or a valid identifier for the target (length, first character, not a
    name the target lacks); declared names (after VAR/PERS/CONST type,
    PROC/FUNC/TRAP/MODULE, FOR) must be unique ignoring case and must not
    reuse a predefined name. Loop counters may repeat (each FOR declares its own).
    """
    t = TARGETS[target]
    if t.header and code.startswith(t.header):
        code = code[len(t.header):]
    words: list[tuple[str, int]] = []
    line = 1
    for m in _TOKEN.finditer(code):
        kind, text = m.lastgroup, m.group()
        if kind == "word":
            words.append((text, line))
        elif kind == "other" and text == '"':
            raise RapidFormatError(f"line {line}: unterminated string")
        line += text.count("\n")
    declared: dict[str, str] = {}
    loop_vars: set[str] = set()
    prev: list[str] = []
    for text, ln in words:
        up = text.upper()
        if up in RESERVED:
            if text != up:
                raise RapidFormatError(f"line {ln}: keyword {text!r} must be upper case")
        else:
            check_identifier(text, target, f"line {ln}", declared=False)
            decl = (
                (len(prev) >= 2 and prev[-2] in _DECL_STORAGE)
                or (prev and prev[-1] in _DECL_ROUTINE)
                or (len(prev) >= 2 and prev[-2] == "FUNC")
            )
            if prev and prev[-1] == "FOR":
                loop_vars.add(text.lower())
            elif decl:
                if prev and prev[-1] == "FUNC":
                    decl = False  # FUNC <type> <name>: the type is not declared
                else:
                    check_identifier(text, target, f"line {ln}")
                    key = text.lower()
                    if key in declared:
                        raise DuplicateNameError(
                            f"line {ln}: {text!r} is declared twice (ignoring case: {declared[key]!r})", text)
                    declared[key] = text
        prev = (prev + [up if up in RESERVED else text])[-2:]
    clash = loop_vars & set(declared)
    if clash:
        raise RapidFormatError(f"loop counter {sorted(clash)[0]!r} is also a declared name")
    return declared
