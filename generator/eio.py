"""The signals of an ABB I/O configuration file (EIO.cfg, section ``EIO_SIGNAL:``) for `fswgen run --signals`.

The format as found in RobotWare backups: a header line (``EIO:CFG_1.0:...``), sections that start with a
line ``NAME:`` and are separated by ``#`` lines, one instance per line of ``-Attribute value`` pairs (a value
quoted or bare), a line continued on the next by a trailing backslash. Only ``-Name`` and ``-SignalType``
(DI, DO, AI, AO, GI, GO) are used, plus the bit count of a group signal from ``-DeviceMap`` (IRC5) or
``-UnitMap`` (S4C), e.g. ``"0-7"`` = 8 bits.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from fswgen.reference.input_error import InputError

_KINDS = {"DI": "di", "DO": "do", "AI": "ai", "AO": "ao", "GI": "gi", "GO": "go"}
_ATTR = re.compile(r'\s*-(\w+)\s+("(?:[^"\\]|\\.)*"|[^\s"]+)')
_SECTION = re.compile(r"^([A-Z][A-Z0-9_]*):\s*$")
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,31}")


class EioError(InputError):
    """A line of the file that is not a signal instance; str() is one line naming the file and line."""


@dataclass(frozen=True)
class EioSignal:
    name: str
    kind: str                 # di do ai ao gi go
    bits: int | None = None   # group signals: the bits of the device map
    line: int = 0


def _bits(mapping: str, where: str) -> int:
    n = 0
    for part in mapping.split(","):
        lo, sep, hi = part.strip().partition("-")
        if not lo.isdigit() or (sep and not hi.isdigit()):
            raise EioError(f"{where}: device map {mapping!r}: expected bit numbers like \"0-7\"")
        a, b = int(lo), int(hi) if sep else int(lo)
        if b < a:
            raise EioError(f"{where}: device map {mapping!r}: a range runs from low to high")
        n += b - a + 1
    if not 1 <= n <= 32:
        raise EioError(f"{where}: device map {mapping!r}: a group signal has 1 to 32 bits")
    return n


def parse_eio_signals(text: str, filename: str = "EIO.cfg") -> list[EioSignal]:
    """The signals declared in the ``EIO_SIGNAL`` section of ``text``."""
    out: list[EioSignal] = []
    seen: dict[str, int] = {}
    section = None
    pending, start = "", 0
    for no, raw in enumerate(text.splitlines(), 1):
        line = raw.rstrip()
        if pending:
            line, lineno = pending + " " + line.lstrip(), start
        else:
            lineno = no
        if line.endswith("\\"):
            if not pending:
                start = no
            pending = line[:-1]
            continue
        pending = ""
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        m = _SECTION.match(stripped)
        if m:
            section = m[1]
            continue
        if section != "EIO_SIGNAL":
            continue
        where = f"{filename}:{lineno}"
        attrs, pos = {}, 0
        while pos < len(line) and line[pos:].strip():
            a = _ATTR.match(line, pos)
            if a is None:
                raise EioError(f"{where}: expected -Attribute value pairs, found {line[pos:].strip()[:30]!r}")
            value = a[2][1:-1] if a[2].startswith('"') else a[2]
            attrs[a[1].lower()] = value
            pos = a.end()
        name, stype = attrs.get("name"), attrs.get("signaltype")
        if not name or not stype:
            raise EioError(f"{where}: a signal needs -Name and -SignalType")
        if not _NAME.fullmatch(name):
            raise EioError(f"{where}: signal name {name!r} is not a RAPID identifier")
        kind = _KINDS.get(stype.upper())
        if kind is None:
            raise EioError(f"{where}: -SignalType {stype!r}: expected DI, DO, AI, AO, GI or GO")
        if name.lower() in seen:
            raise EioError(f"{where}: signal {name!r} is also declared on line {seen[name.lower()]}")
        seen[name.lower()] = lineno
        bits = None
        mapping = attrs.get("devicemap", attrs.get("unitmap"))
        if kind in ("gi", "go") and mapping:
            bits = _bits(mapping, where)
        out.append(EioSignal(name, kind, bits, lineno))
    if pending:
        raise EioError(f"{filename}:{start}: the file ends inside a continued line (trailing '\\')")
    return out


def read_eio_signals(path: Path | str) -> list[EioSignal]:
    """Read ``path`` through the bounded reader; EioError (one line) for a file that cannot be read or parsed."""
    from fswgen.files import InputFileError, read_input_text

    try:
        text = read_input_text(path, encoding="latin-1")
    except InputFileError as exc:
        raise EioError(f"{path}: {exc}") from None
    return parse_eio_signals(text, str(path))
