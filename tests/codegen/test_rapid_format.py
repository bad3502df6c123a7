"""The number formatter, string escaping and identifier checks of generator/rapid_format.py."""

import re
from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fswgen.rapid_format import (
    DuplicateNameError,
    RapidFormatError,
    check_identifier,
    rapid_num,
    rapid_string,
    scan_identifiers,
)

POSITIONAL = re.compile(r"-?\d+(\.\d+)?\Z")


def nearest_f32(q: Fraction) -> np.float32:
    """The float32 nearest to the exact rational q (ties to even), found without any float parsing."""
    guess = np.float32(float(q))  # a neighbour of the answer; refined exactly below
    best = None
    for cand in (np.nextafter(guess, np.float32(-np.inf)), guess, np.nextafter(guess, np.float32(np.inf))):
        err = abs(Fraction(float(cand)) - q)
        even = int(np.array(cand, dtype=np.float32).view(np.uint32)) % 2 == 0
        if best is None or err < best[0] or (err == best[0] and even):
            best = (err, cand)
    return best[1]


def significant_digits(s: str) -> int:
    return len(s.lstrip("-").replace(".", "").lstrip("0").rstrip("0")) if s.strip("-0.") else 0


finite_f32 = st.integers(0, 2**32 - 1).map(lambda b: np.array(b, dtype=np.uint32).view(np.float32)).filter(
    lambda v: np.isfinite(v) and (v == 0 or abs(v) >= np.finfo(np.float32).tiny))


@pytest.mark.slow  # a property test (hypothesis): python -m pytest -m 'not slow' leaves it out
@settings(max_examples=700, deadline=None)
@given(finite_f32)
def test_formatter_round_trips_float32_exactly(v):
    s = rapid_num(float(v))
    assert POSITIONAL.match(s), s
    assert significant_digits(s) <= 9
    back = nearest_f32(Fraction(s))
    assert back == v or (v == 0 and back == 0), (float(v), s)


@pytest.mark.slow  # a property test (hypothesis): python -m pytest -m 'not slow' leaves it out
@settings(max_examples=200, deadline=None)
@given(finite_f32.filter(lambda v: v != 0))
def test_formatter_is_shortest(v):
    s = rapid_num(float(v))
    n = significant_digits(s)
    if n <= 1:
        return
    d = Decimal(s)
    # every decimal with one digit fewer, rounded down or up, reads as another float32
    exp = d.adjusted() - (n - 2)
    for rounding in ("ROUND_FLOOR", "ROUND_CEILING"):
        shorter = d.quantize(Decimal(1).scaleb(exp), rounding=rounding)
        assert nearest_f32(Fraction(shorter)) != v, (s, str(shorter))


@pytest.mark.slow  # a property test (hypothesis): python -m pytest -m 'not slow' leaves it out
@settings(max_examples=300, deadline=None)
@given(st.floats(min_value=-1e6, max_value=1e6, allow_nan=False))
def test_formatter_of_a_float64_reads_back_as_its_float32(x):
    if x != 0 and abs(np.float32(x)) < np.finfo(np.float32).tiny:
        return
    assert nearest_f32(Fraction(rapid_num(x))) == np.float32(x)


def test_formatter_round_trips_a_large_random_sample():
    """20 000 random float32 bit patterns: positional, <= 9 digits, parsed back (via float64) equal."""
    bits = np.random.default_rng(20090610).integers(0, 2**32, size=20000, dtype=np.uint64).astype(np.uint32)
    vals = bits.view(np.float32)
    vals = vals[np.isfinite(vals) & ((vals == 0) | (np.abs(vals) >= np.finfo(np.float32).tiny))]
    assert len(vals) > 19000
    for v in vals:
        s = rapid_num(float(v))
        assert POSITIONAL.match(s) and significant_digits(s) <= 9, s
        assert np.float32(float(s)) == v, (float(v), s)


@pytest.mark.parametrize("x,text", [
    (0.1, "0.1"), (3.7, "3.7"), (4.17, "4.17"), (-0.74, "-0.74"), (5, "5"), (-0.0, "0"), (0.0, "0"),
    (1e-5, "0.00001"), (2.5e-7, "0.00000025"), (123456789.0, "123456790"), (16777217.0, "16777216"),
    (-1.8476, "-1.8476"), (0.011287623452, "0.011287623"),
])
def test_formatter_hand_values(x, text):
    assert rapid_num(x) == text


@pytest.mark.parametrize("x", [float("nan"), float("inf"), -float("inf"), 1e39, -4e38, 1e-40, "3.7", None, True])
def test_formatter_refuses(x):
    with pytest.raises(RapidFormatError):
        rapid_num(x)


def test_formatter_is_locale_independent(monkeypatch):
    import locale
    for name in ("de_DE.UTF-8", "fr_FR.UTF-8"):
        try:
            locale.setlocale(locale.LC_NUMERIC, name)
        except locale.Error:
            continue
        try:
            assert rapid_num(1.01) == "1.01"
        finally:
            locale.setlocale(locale.LC_NUMERIC, "C")


# ----------------------------------------------------------------- strings
def test_string_escapes_quote_and_backslash():
    assert rapid_string('say "hi"') == '"say ""hi"""'
    assert rapid_string("C:\\log") == '"C:\\\\log"'
    assert rapid_string("") == '""'


def test_string_length_limit_counts_the_escaped_text():
    assert rapid_string("x" * 80) == '"' + "x" * 80 + '"'
    with pytest.raises(RapidFormatError, match="81 characters"):
        rapid_string("x" * 81)
    with pytest.raises(RapidFormatError, match="81 characters"):
        rapid_string("x" * 79 + '"')


@pytest.mark.parametrize("text", ["line\nbreak", "tab\there", "caf\u00e9", "\x00"])
def test_string_refuses_non_printable_ascii(text):
    with pytest.raises(RapidFormatError, match="printable ASCII"):
        rapid_string(text, "job.name")


# ----------------------------------------------------------------- identifiers
@pytest.mark.parametrize("name", ["a", "FswFig7", "e1_1", "KB1MKB2", "x" * 32])
def test_identifier_valid_irc5(name):
    assert check_identifier(name, "irc5") == name


@pytest.mark.parametrize("name,target,why", [
    ("1abc", "irc5", "start with a letter"),
    ("_abc", "irc5", "start with a letter"),
    ("a-b", "irc5", "only letters, digits and _"),
    ("a b", "irc5", "only letters, digits and _"),
    ("\u00e4bc", "irc5", "start with a letter"),
    ("x" * 33, "irc5", "at most 32"),
    ("x" * 17, "s4c", "at most 16"),
    ("endif", "irc5", "reserved word"),
    ("Module", "irc5", "reserved word"),
    ("num", "irc5", "predefined"),
    ("Write", "irc5", "predefined"),
    ("Max", "s4c", "does not exist on s4c"),
    ("dnum", "s4c", "does not exist on s4c"),
    ("", "irc5", "empty"),
])
def test_identifier_refused(name, target, why):
    with pytest.raises(RapidFormatError, match=why):
        check_identifier(name, target)


def test_identifier_limits_per_target_and_referenced_names():
    assert check_identifier("x" * 16, "s4c") == "x" * 16
    assert check_identifier("x" * 17, "irc5") == "x" * 17
    assert check_identifier("tool0", "irc5", declared=False) == "tool0"  # may be used, not declared
    with pytest.raises(RapidFormatError, match="predefined"):
        check_identifier("tool0", "irc5")


def _mod(body: str) -> str:
    return "MODULE M\n" + body + "ENDMODULE\n"


def test_scan_finds_case_insensitive_duplicates():
    with pytest.raises(DuplicateNameError) as exc:
        scan_identifiers(_mod("  VAR num ab;\n  CONST num AB := 1;\n"))
    assert exc.value.name == "AB"
    with pytest.raises(DuplicateNameError):
        scan_identifiers(_mod("  VAR num m;\n"))  # the module's own name


def test_scan_returns_declared_names_and_ignores_strings_and_comments():
    code = _mod('  ! VAR num x; endif\n  CONST string S := "VAR num x; ENDIF";\n'
                "  PROC Main2()\n    FOR i FROM 1 TO 2 DO\n    ENDFOR\n"
                "    FOR i FROM 1 TO 2 DO\n    ENDFOR\n  ENDPROC\n"
                "  FUNC num F(num k)\n    RETURN k;\n  ENDFUNC\n")
    assert scan_identifiers(code) == {"m": "M", "s": "S", "main2": "Main2", "f": "F"}


@pytest.mark.parametrize("body,target,why", [
    ("  Var num x;\n", "irc5", "upper case"),
    ("  VAR num " + "y" * 17 + ";\n", "s4c", "at most 16"),
    ("  PROC p()\n    x := Max(1, 2);\n  ENDPROC\n", "s4c", "does not exist on s4c"),
    ("  VAR num Write;\n", "irc5", "predefined"),
    ('  VAR string s := "open;\n', "irc5", "unterminated string"),
])
def test_scan_refuses(body, target, why):
    with pytest.raises(RapidFormatError, match=why):
        scan_identifiers(_mod(body), target)
