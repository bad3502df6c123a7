"""Pure helpers called by the generated Python code (float32 arithmetic, built-in functions).

Invariant: every RAPID ``num`` value is a Python float that is exactly representable in IEEE
binary32. One +, -, *, / or sqrt of two binary32 values computed in binary64 and rounded once
to binary32 is correctly rounded (binary64 has more than 2*24+2 bits), so the generated code
does Python float arithmetic and rounds each result with ``_u(_p(x))[0]`` (struct 'f'
pack/unpack is IEEE round-to-nearest-even; measured faster than numpy.float32 conversion,
ctypes.c_float or array('f'); numpy float32 scalar arithmetic was faster still but its
promotion rules with Python floats differ between numpy 1.x and 2.x).
"""
from __future__ import annotations

import math
import re
import struct
from decimal import ROUND_DOWN, ROUND_HALF_UP, Context, Decimal

from .errors import ERRNUM, FatalError, RapidRunError, run_error, sys_error

_F = struct.Struct("<f")
_p = _F.pack
_u = _F.unpack

STRMAX = 80


def f32(x: float) -> float:
    return _u(_p(x))[0]


class _Absent:
    __slots__ = ()

    def __repr__(self):
        return "<absent>"

    def __bool__(self):
        return False


ABSENT = _Absent()      # value of an optional parameter that was not given
SKIP = object()         # marker: a condition was skipped by TRYNEXT


def pres(v):
    if v is ABSENT:
        raise run_error("ERR_NOTPRES", "optional parameter not present")
    return v


def ix(i, n):
    """0-based list index of RAPID index i (1-based, must be integral) in a dimension of size n."""
    try:
        k = int(i)
    except (ValueError, OverflowError):
        raise run_error("ERR_INT_NOTVAL", f"array index {i} is not an integer") from None
    if k != i:
        raise run_error("ERR_INT_NOTVAL", f"array index {i!r} is not an integer")
    if k < 1 or k > n:
        raise run_error("ERR_OUTOFBND", f"array index {k} outside 1..{n}")
    return k - 1


class IxMap(dict):
    """RAPID index (float 1..n) -> 0-based list index, as a dict: ``m[i]`` is ``ix(i, n)``.
    A value that is not an integral 1..n is not a key, and ``__missing__`` gives the error
    ``ix`` raises for it."""
    __slots__ = ("n",)

    def __init__(self, n: int):
        super().__init__((float(k), k - 1) for k in range(1, n + 1))
        self.n = n

    def __missing__(self, i):
        return ix(i, self.n)


def oob(k, n):
    raise run_error("ERR_OUTOFBND", f"array index {k:g} outside 1..{n}")


def cat(a: str, b: str) -> str:
    s = a + b
    if len(s) > STRMAX:
        raise run_error("ERR_STRTOOLNG", f"string of {len(s)} characters (max {STRMAX})")
    return s


def catn(*parts) -> str:
    """a + b + c ...: lengths only grow, so checking the final length is the same as checking
    every intermediate result."""
    s = "".join(parts)
    if len(s) > STRMAX:
        raise run_error("ERR_STRTOOLNG", f"string of {len(s)} characters (max {STRMAX})")
    return s


def strchk(s: str) -> str:
    if len(s) > STRMAX:
        raise run_error("ERR_STRTOOLNG", f"string of {len(s)} characters (max {STRMAX})")
    return s


def intval(x, what="value") -> int:
    try:
        k = int(x)
    except (ValueError, OverflowError):
        raise run_error("ERR_INT_NOTVAL", f"{what} {x} is not an integer") from None
    if k != x:
        raise run_error("ERR_INT_NOTVAL", f"{what} {x!r} is not an integer")
    return k


# DIV / MOD: integer operands required (ERR_INT_NOTVAL). Negative operands: the quotient is
# truncated toward zero and MOD takes the sign of the dividend, as in C (unverified for RAPID:
# the manuals only give positive examples). -7 DIV 2 = -3, -7 MOD 2 = -1, 7 MOD -2 = 1.
def _divmod_trunc(a, b):
    ia = intval(a, "DIV/MOD operand")
    ib = intval(b, "DIV/MOD operand")
    if ib == 0:
        raise run_error("ERR_DIVZERO", "division by zero")
    q = abs(ia) // abs(ib)
    if (ia < 0) != (ib < 0):
        q = -q
    return q, ia - ib * q


def idiv(a, b):
    return _u(_p(float(_divmod_trunc(a, b)[0])))[0]


def imod(a, b):
    return _u(_p(float(_divmod_trunc(a, b)[1])))[0]


def idivd(a, b):
    return float(_divmod_trunc(a, b)[0])


def imodd(a, b):
    return float(_divmod_trunc(a, b)[1])


def setagg(dst: list, src: list):
    """In-place copy of a record/array value (keeps the identity of nested lists, which may
    be referenced by INOUT parameters)."""
    if dst is src:
        return
    if len(dst) != len(src):
        raise run_error("ERR_ILLDIM", f"array size {len(src)} does not match {len(dst)}")
    for i, v in enumerate(src):
        if v.__class__ is list:
            setagg(dst[i], v)
        elif v.__class__ in COPIED_OBJECTS:
            dst[i] = v.copy()
        else:
            dst[i] = v


# Classes of objects that a record may hold and that are copied with it (rawbytes: a record
# component of that type is a value of its own in each copy, not shared); lib_socket adds RawBytes.
COPIED_OBJECTS: set = set()


def copy(v):
    if v.__class__ is list:
        return [copy(x) if x.__class__ is list else (x.copy() if x.__class__ in COPIED_OBJECTS else x)
                for x in v]
    return v


def placeholder(text: str):
    """RobotStudio's placeholder reached by the run: the program is not finished there."""
    raise FatalError("ERR_PLACEHOLDER", f"placeholder {text} (RobotStudio): not runnable")


def forvals(a, b, s=None):
    """Values of a FOR loop variable. Without STEP the step is 1, or -1 when the start value is
    larger than the end value (as the RAPID manual describes FOR; unverified)."""
    if s is None:
        s = 1.0 if a <= b else -1.0
    if s == 0:
        raise run_error("ERR_ARGVALERR", "FOR loop with STEP 0")
    if a == int(a) and b == int(b) and s == int(s) and max(abs(a), abs(b)) < 16777216:
        ia, ib, is_ = int(a), int(b), int(s)
        return map(float, range(ia, ib + (1 if is_ > 0 else -1), is_))
    return _forgen(a, b, s)


def _forgen(a, b, s):
    i = a
    while (i <= b) if s > 0 else (i >= b):
        yield i
        n = _u(_p(i + s))[0]
        if n == i:        # step below float32 resolution: RAPID would loop forever
            raise run_error("ERR_ARGVALERR", "FOR loop step too small to change the variable")
        i = n


# ---------------------------------------------------------------- math (degrees)
def b_abs(x):
    return abs(x)


def b_sqrt(x):
    if x < 0:
        raise run_error("ERR_ARGVALERR", f"Sqrt of negative value {x:g}")
    return _u(_p(math.sqrt(x)))[0]


def b_exp(x):
    try:
        return _u(_p(math.exp(x)))[0]
    except OverflowError:
        raise run_error("ERR_NUMOVERFLOW", f"Exp({x:g}) overflows") from None


def b_pow(b, e):
    try:
        return _u(_p(math.pow(b, e)))[0]
    except OverflowError:
        raise run_error("ERR_NUMOVERFLOW", f"Pow({b:g}, {e:g}) overflows") from None
    except (ValueError, ZeroDivisionError):
        raise run_error("ERR_ARGVALERR", f"Pow({b:g}, {e:g}) is undefined") from None


_D2R = math.pi / 180.0
_R2D = 180.0 / math.pi


def _angle(x):
    # math.sin(inf) is a Python ValueError; an inf sensor value (AInput) must be a RAPID error
    if math.isinf(x):
        raise run_error("ERR_ARGVALERR", f"angle {x} is not finite")
    return x * _D2R


def b_sin(x):
    return _u(_p(math.sin(_angle(x))))[0]


def b_cos(x):
    return _u(_p(math.cos(_angle(x))))[0]


def b_tan(x):
    return _u(_p(math.tan(_angle(x))))[0]


def b_asin(x):
    if not -1.0 <= x <= 1.0:
        raise run_error("ERR_ARGVALERR", f"ASin({x:g}) outside -1..1")
    return _u(_p(math.asin(x) * _R2D))[0]


def b_acos(x):
    if not -1.0 <= x <= 1.0:
        raise run_error("ERR_ARGVALERR", f"ACos({x:g}) outside -1..1")
    return _u(_p(math.acos(x) * _R2D))[0]


def b_atan(x):
    return _u(_p(math.atan(x) * _R2D))[0]


def b_atan2(y, x):
    return _u(_p(math.atan2(y, x) * _R2D))[0]


def b_min(a, b):
    return a if a <= b else b


def b_max(a, b):
    return a if a >= b else b


# ---------------------------------------------------------------- decimal rounding
def _dec_str(v: float, d: int, mode) -> str:
    """v (exact binary value) rounded to d decimals; mode ROUND_HALF_UP is half away from zero."""
    if mode is ROUND_HALF_UP and d <= 12:
        # Fast path: '%.*f' is correctly rounded (ties to even) on the exact binary value; it
        # differs from half-away-from-zero only on an exact tie, and for a float32 value and
        # d <= 12, |v| * 10**d is computed exactly in binary64 (24 + 28 bits < 53).
        t = abs(v) * (10.0 ** d)
        if t - math.floor(t) != 0.5:
            return "%.*f" % (d, v)
    # The exact value of a binary64 number has at most 309 integer digits and 1074 decimals: with
    # more decimals than that the digits do not change (and NumToStr is too long anyway), and the
    # context holds every digit (the default 28 digits raised InvalidOperation for NumToStr(1E30, 13)).
    d = min(d, 1100)
    q = Decimal(v).quantize(Decimal(1).scaleb(-d), rounding=mode, context=_DEC_CTX)
    return f"{q:f}"


_DEC_CTX = Context(prec=1500)


def _nozero_sign(s: str) -> str:
    # "-0.00" is written "0.00" (unverified: what NumToStr prints for a negative value that
    # rounds to zero).
    if s.startswith("-") and not s.strip("-0."):
        return s[1:]
    return s


def b_numtostr(v, dec, exp=ABSENT):
    d = intval(dec, "NumToStr decimals")
    if d < 0:
        raise run_error("ERR_ARGVALERR", f"NumToStr decimals {d} < 0")
    if d > STRMAX:
        raise run_error("ERR_STRTOOLNG", f"NumToStr with {d} decimals is longer than {STRMAX} characters")
    if exp is not ABSENT:
        s = "%.*E" % (d, v)
        m, e = s.split("E")
        return strchk(f"{m}E{int(e):+03d}")
    if not math.isfinite(v):
        raise run_error("ERR_ARGVALERR", f"NumToStr of {v}")
    return strchk(_nozero_sign(_dec_str(v, d, ROUND_HALF_UP)))


_POW10 = [10.0 ** k for k in range(13)]
_INF = float("inf")
_floor = math.floor


def b_numtostr_k(v, d):
    """NumToStr(v, d) for a constant integral 0 <= d <= 12 (the common case, checked at load)."""
    t = (v if v >= 0 else -v) * _POW10[d]
    if not t < _INF:
        raise run_error("ERR_ARGVALERR", f"NumToStr of {v}")
    if t - _floor(t) != 0.5:
        s = "%.*f" % (d, v)
    else:
        s = _dec_str(v, d, ROUND_HALF_UP)
    if s[0] == "-" and not s.strip("-0."):
        s = s[1:]
    if len(s) > STRMAX:
        raise run_error("ERR_STRTOOLNG", f"string of {len(s)} characters (max {STRMAX})")
    return s


def _make_nts(d: int):
    """b_numtostr_k(v, d) for one d: the same result and errors, fewer operations.

    t = v * 10**d is exact for a float32 v (see _dec_str) and has the sign of v; every tie
    (``|t| - floor(|t|) == 0.5``) has ``t % 1.0 == 0.5``, and whatever else passes that test
    only takes the exact path of _dec_str, which gives the same digits. The result has at
    most 1 + 39 + 1 + 12 characters, below STRMAX, so no length check is needed."""
    scale = _POW10[d]
    fmt = "%." + str(d) + "f"

    def nts(v):
        t = v * scale
        if not -_INF < t < _INF:
            raise run_error("ERR_ARGVALERR", f"NumToStr of {v}")
        if t % 1.0 != 0.5:
            s = fmt % v
        else:
            s = _dec_str(v, d, ROUND_HALF_UP)
        if s[0] == "-" and not s.strip("-0."):
            s = s[1:]
        return s

    def nts0(v):
        # an integral float prints as its exact integer ('%.0f' does too; -0.0 -> "0")
        try:
            integral = v.is_integer()
        except AttributeError:
            return nts(v)
        return str(int(v)) if integral else nts(v)

    f = nts0 if d == 0 else nts
    f.__name__ = f.__qualname__ = f"b_nts{d}"
    return f


_NTS = {f"_b_nts{d}": _make_nts(d) for d in range(13)}


def b_round(v, dec=ABSENT):
    d = 0 if dec is ABSENT else intval(dec, "Round decimals")
    if d < 0 or not math.isfinite(v):
        raise run_error("ERR_ARGVALERR", f"Round({v}, {d})")
    return _u(_p(float(_dec_str(v, d, ROUND_HALF_UP))))[0]


def b_trunc(v, dec=ABSENT):
    d = 0 if dec is ABSENT else intval(dec, "Trunc decimals")
    if d < 0 or not math.isfinite(v):
        raise run_error("ERR_ARGVALERR", f"Trunc({v}, {d})")
    return _u(_p(float(_dec_str(v, d, ROUND_DOWN))))[0]


def b_roundd(v, dec=ABSENT):
    d = 0 if dec is ABSENT else intval(dec, "Round decimals")
    return float(_dec_str(v, d, ROUND_HALF_UP))


# ---------------------------------------------------------------- strings
def fmt_num(v: float) -> str:
    """Default text of a num (TPWrite/Write \\Num, ValToStr): 6 significant digits, trailing
    zeros dropped, exponent form E+nn outside the %g range (unverified against a controller)."""
    if v == 0:
        return "0"
    s = "%.6g" % v
    if "e" in s:
        m, e = s.split("e")
        s = f"{m}E{int(e):+03d}"
    return s


def fmt_dnum(v: float) -> str:
    if v == 0:
        return "0"
    s = "%.15g" % v
    if "e" in s:
        m, e = s.split("e")
        s = f"{m}E{int(e):+03d}"
    return s


def fmt_value(v, top=True) -> str:
    if v is True:
        return "TRUE"
    if v is False:
        return "FALSE"
    if isinstance(v, float):
        return fmt_num(v)
    if isinstance(v, str):
        # a string alone is returned unchanged; inside a record it is quoted (unverified)
        return v if top else '"' + v + '"'
    if isinstance(v, list):
        return "[" + ",".join(fmt_value(x, False) for x in v) + "]"
    return str(v)


def b_valtostr(v):
    return strchk(fmt_value(v))


def b_strlen(s):
    return float(len(s))


def b_strpart(s, start, n):
    a = intval(start, "StrPart position")
    k = intval(n, "StrPart length")
    if a < 1 or k < 0 or a - 1 + k > len(s):
        raise run_error("ERR_ARGVALERR",
                        f"StrPart position {a} length {k} outside string of length {len(s)}")
    return s[a - 1:a - 1 + k]


def b_offs(p, dx, dy, dz):
    t = p[0]
    return [[_u(_p(t[0] + dx))[0], _u(_p(t[1] + dy))[0], _u(_p(t[2] + dz))[0]],
            p[1][:], p[2][:], p[3][:]]


def b_dim(a, d):
    k = intval(d, "Dim dimension")
    x = a
    for _ in range(k - 1):
        if not isinstance(x, list) or not x or not isinstance(x[0], list):
            raise run_error("ERR_ARGVALERR", f"array has no dimension {k}")
        x = x[0]
    if k < 1:
        raise run_error("ERR_ARGVALERR", f"array has no dimension {k}")
    return float(len(x))


_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


def parse_num(text: str, dnum: bool = False):
    """The value of a number written as a RAPID literal (spaces around it allowed), rounded to
    float32 unless dnum; None if the text is not a number or the value is out of range."""
    s = text.strip()
    if not _NUMBER.match(s):
        return None
    v = float(s)
    if not dnum:
        try:
            v = f32(v)
        except OverflowError:
            return None
    return v if math.isfinite(v) else None


def byte_value(v: float, what: str) -> int:
    """A byte 0..255 given as a num; ERR_ARGVALERR for anything else."""
    if not 0 <= v <= 255 or v != int(v):   # NaN and inf fail the range test
        raise run_error("ERR_ARGVALERR", f"{what} = {v:g} is not a byte 0..255")
    return int(v)


def fmt_optional(num, bool_, pos, orient, dnum) -> str:
    """The text of TPWrite's / Write's optional value (\\Num, \\Bool, \\Pos, \\Orient, \\Dnum)."""
    if num is not ABSENT:
        return fmt_num(num)
    if bool_ is not ABSENT:
        return "TRUE" if bool_ else "FALSE"
    if pos is not ABSENT:
        return fmt_value(pos)
    if orient is not ABSENT:
        return fmt_value(orient)
    if dnum is not ABSENT:
        return fmt_dnum(dnum)
    return ""


def rerr(n):
    """RAISE n: a user error number or an ERR_* constant."""
    return RapidRunError(float(n), "raised by RAISE")



def dchk(x: float) -> float:
    """A dnum operator's result: beyond the float64 range (inf) is ERR_NUMOVERFLOW, as for num."""
    if x - x != 0.0:   # inf or nan (an operand already out of range cannot be one: it raised)
        raise run_error("ERR_NUMOVERFLOW", "the result is out of the dnum range"
                                           " (its magnitude is at most 1.79769E+308)")
    return x


def conv(e: BaseException) -> RapidRunError:
    """Python arithmetic exceptions of the generated code -> RAPID errors (same traceback)."""
    if e.__class__ is RapidRunError:
        return e
    if isinstance(e, ZeroDivisionError):
        ne = RapidRunError(ERRNUM["ERR_DIVZERO"], "division by zero")
    elif isinstance(e, OverflowError):
        # Python's wording ("float too large to pack with f format") names its own internals:
        # the float32 rounding of a num result beyond the num range, or an integer conversion
        ne = RapidRunError(ERRNUM["ERR_NUMOVERFLOW"], "the result is out of the num range (its magnitude is"
                                                      " at most 3.40282E+38)" if "pack" in str(e)
                           else "the value is out of range (an overflow)")
    else:
        ne = RapidRunError(ERRNUM["ERR_ARGVALERR"], str(e))
    ne.__traceback__ = e.__traceback__
    return ne


CATCH = (RapidRunError, ZeroDivisionError, OverflowError)


MAX_RETRIES = 4   # RETRY limit per failing statement (RobotWare's default "No Of Retry")


def retry(n):
    # Unverified: what RobotWare does past the retry limit; here ERR_EXCRTYMAX propagates to
    # the caller (the handler that asked for the RETRY is not entered again).
    if n >= MAX_RETRIES:
        raise run_error("ERR_EXCRTYMAX", f"more than {MAX_RETRIES} RETRY of one statement")
    return n + 1


def fncnoret():
    raise run_error("ERR_FNCNORET", "function ended without RETURN")


class GotoJump(Exception):
    """GOTO out of a FOR or WHILE to a label of an enclosing statement list: caught by that
    list's label loop (machine ``m``), which goes on at label block ``k``. Not a RAPID error."""

    __slots__ = ("m", "k")

    def __init__(self, m: int, k: int):
        self.m, self.k = m, k


BASE_NS = {
    "_p": _p, "_u": _u, "_ix": ix, "_oob": oob, "_cat": cat, "_strchk": strchk,
    "_idiv": idiv, "_imod": imod, "_idivd": idivd, "_imodd": imodd, "_setagg": setagg,
    "_copy": copy, "_dchk": dchk, "_placeholder": placeholder, "_forvals": forvals, "_ABSENT": ABSENT,
    "_SKIP": SKIP, "_pres": pres,
    "_CATCH": CATCH, "_conv": conv, "_rerr": rerr, "_fncnoret": fncnoret, "_retry": retry,
    "_RapidRunError": RapidRunError, "_intval": intval, "_syserr": sys_error, "_GOTO": GotoJump,
    "_b_abs": b_abs, "_b_sqrt": b_sqrt, "_b_exp": b_exp, "_b_pow": b_pow, "_b_sin": b_sin,
    "_b_cos": b_cos, "_b_tan": b_tan, "_b_asin": b_asin, "_b_acos": b_acos, "_b_atan": b_atan,
    "_b_atan2": b_atan2, "_b_min": b_min, "_b_max": b_max, "_b_numtostr": b_numtostr,
    "_b_numtostr_k": b_numtostr_k, "_catn": catn,
    "_b_round": b_round, "_b_trunc": b_trunc, "_b_roundd": b_roundd, "_b_valtostr": b_valtostr,
    "_b_strlen": b_strlen, "_b_strpart": b_strpart, "_b_offs": b_offs, "_b_dim": b_dim,
    "_fmt_num": fmt_num, "_fmt_dnum": fmt_dnum, "_fmt_value": fmt_value,
    "_ixmap": IxMap, **_NTS,
}
