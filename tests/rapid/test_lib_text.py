"""String functions, from the examples and rules of ABB's pages: positions are 1-based,
a search that finds nothing returns StrLen + 1, StrToVal returns FALSE and leaves the variable
unchanged when the text is not a value of its type."""
from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fswgen.reference.rapid import RapidRuntimeError, RapidSemanticError
from fswgen.reference.rapid.lib_text import read_value


def tp(rapid, body, decls=""):
    _, res = rapid(f"""
        {decls}
        PROC main()
          {body}
        ENDPROC""")
    return res.tp_lines


def test_strfind(rapid):
    # ABB's examples: StrFind("Robotics", 1, "aeiou") = 2; StrFind("Robotics", 1, "aeiou" \NotInSet) = 1;
    # StrFind("IRB 6400", 1, STR_DIGIT) = 5; StrFind("Robotics", 1, STR_WHITE) = 9 (not found: StrLen + 1)
    assert tp(rapid, """
          TPWrite "" \\Num:=StrFind("Robotics", 1, "aeiou");
          TPWrite "" \\Num:=StrFind("Robotics", 1, "aeiou" \\NotInSet);
          TPWrite "" \\Num:=StrFind("IRB 6400", 1, STR_DIGIT);
          TPWrite "" \\Num:=StrFind("Robotics", 1, STR_WHITE);
          TPWrite "" \\Num:=StrFind("Robotics", 3, "aeiou");
          TPWrite "" \\Num:=StrFind("Robotics", 9, "aeiou");""") == ["2", "1", "5", "9", "4", "9"]


def test_strmatch_and_strmemb(rapid):
    # StrMatch("Robotics", 1, "bo") = 3; StrMatch("Robotics", 1, "XYZ") = 9 (not found)
    # StrMemb("Robotics", 2, "aeiou") = TRUE; StrMemb("Robotics", 3, "aeiou") = FALSE;
    # StrMemb("S-721 68 VÄSTERÅS", 3, STR_DIGIT) = TRUE
    assert tp(rapid, """
          TPWrite "" \\Num:=StrMatch("Robotics", 1, "bo");
          TPWrite "" \\Num:=StrMatch("Robotics", 1, "XYZ");
          TPWrite "" \\Num:=StrMatch("Robotics", 4, "o");
          TPWrite "" \\Bool:=StrMemb("Robotics", 2, "aeiou");
          TPWrite "" \\Bool:=StrMemb("Robotics", 3, "aeiou");
          TPWrite "" \\Bool:=StrMemb("S-721 68 VASTERAS", 3, STR_DIGIT);""") == [
        "3", "9", "4", "TRUE", "FALSE", "TRUE"]


def test_strorder(rapid):
    # StrOrder("FIRST", "SECOND", STR_UPPER) = TRUE; a beginning comes first; equal strings: FALSE
    assert tp(rapid, """
          TPWrite "" \\Bool:=StrOrder("FIRST", "SECOND", STR_UPPER);
          TPWrite "" \\Bool:=StrOrder("SECOND", "FIRST", STR_UPPER);
          TPWrite "" \\Bool:=StrOrder("FIRS", "FIRST", STR_UPPER);
          TPWrite "" \\Bool:=StrOrder("FIRST", "FIRST", STR_UPPER);
          TPWrite "" \\Bool:=StrOrder("b", "a", "ba");
          TPWrite "" \\Bool:=StrOrder("Z1", "ZA", STR_UPPER);""") == [
        "TRUE", "FALSE", "TRUE", "FALSE", "TRUE", "FALSE"]


def test_strmap(rapid):
    # StrMap("Robotics", STR_LOWER, STR_UPPER) = "ROBOTICS"; StrMap("Robotics", "aeiou", "AEIOU") = "RObOtIcs"
    assert tp(rapid, """
          TPWrite StrMap("Robotics", STR_LOWER, STR_UPPER);
          TPWrite StrMap("Robotics", "aeiou", "AEIOU");
          TPWrite StrMap("1,5", ",", ".");
          TPWrite StrMap("abc", "abc", "x");""") == ["ROBOTICS", "RObOtIcs", "1.5", "xbc"]


def test_predefined_strings(rapid):
    lines = tp(rapid, """
          TPWrite STR_DIGIT;
          TPWrite "" \\Num:=StrLen(STR_WHITE);
          TPWrite StrPart(STR_UPPER, 1, 26);
          TPWrite StrPart(STR_LOWER, 1, 26);""")
    assert lines == ["0123456789", "1", "ABCDEFGHIJKLMNOPQRSTUVWXYZ", "abcdefghijklmnopqrstuvwxyz"]
    with pytest.raises(RapidSemanticError, match="constant"):
        rapid.load("PROC main()\n STR_DIGIT := \"x\";\nENDPROC")


def test_strtoval_every_type(rapid):
    vc, res = rapid("""
        VAR num n := 7;
        VAR bool b;
        VAR string s;
        VAR pos p;
        VAR robtarget rt;
        VAR num arr{3};
        VAR bool ok{8};
        PROC main()
          ok{1} := StrToVal("3.85", n);
          ok{2} := StrToVal("TRUE", b);
          ok{3} := StrToVal("[600, 500, 225.3]", p);
          ok{4} := StrToVal(\"\"\"a \"\"\"\"q\"\"\"\" b\"\"\", s);
          ok{5} := StrToVal("[[1,2,3],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]]", rt);
          ok{6} := StrToVal("[1, 2, 3]", arr);
          ok{7} := StrToVal("3.85a", n);
          ok{8} := StrToVal("[1, 2]", p);
        ENDPROC""")
    assert vc.data("ok") == [True] * 6 + [False, False]
    assert vc.data("n") == pytest.approx(3.85)        # unchanged by the failed conversions
    assert vc.data("b") is True
    assert vc.data("p") == pytest.approx([600.0, 500.0, 225.3])
    assert vc.data("s") == 'a "q" b'
    assert vc.data("rt")[0] == [1.0, 2.0, 3.0]
    assert vc.data("arr") == [1.0, 2.0, 3.0]


def test_strtoval_into_a_local_and_a_parameter(rapid):
    _, res = rapid("""
        PROC read(INOUT num x)
          IF NOT StrToVal("-12.5E1", x) THEN
            TPWrite "no";
          ENDIF
        ENDPROC
        PROC main()
          VAR num k := 1;
          read k;
          TPWrite "" \\Num:=k;
        ENDPROC""")
    assert res.tp_lines == ["-125"]


def test_strtoval_needs_a_variable(rapid):
    with pytest.raises(RapidSemanticError):
        rapid.load("""
            VAR bool ok;
            PROC main()
              ok := StrToVal("1", 5);
            ENDPROC""")


def test_position_outside_the_string_is_an_argument_error(rapid):
    for call in ('StrFind("abc", 5, "a")', 'StrMatch("abc", 0, "a")', 'StrFind("abc", 1.5, "a")'):
        with pytest.raises(RapidRuntimeError, match="ERR_ARGVALERR|ERR_INT_NOTVAL"):
            rapid(f"""
                VAR num n;
                PROC main()
                  n := {call};
                ENDPROC""")
    with pytest.raises(RapidRuntimeError, match="ERR_ARGVALERR"):
        rapid("""
            VAR bool b;
            PROC main()
              b := StrMemb("abc", 4, "a");
            ENDPROC""")


def test_constant_arguments_fold_to_the_same_value(rapid):
    # a call with literal arguments is evaluated at load time by the same functions
    prog = rapid.load("""
        CONST num k := StrFind("Robotics", 1, "aeiou");
        PROC main()
        ENDPROC""")
    assert "_b_strfind" not in prog.source


_TYPES = ["num", "bool", "string", "pos", "orient", "robtarget", "dnum"]


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet='[]0123456789.,-+eE "TRUEFALSrue\\x', max_size=80), st.sampled_from(_TYPES))
def test_strtoval_reader_never_fails_on_any_text(text, t):
    v = read_value(text, t)
    if v is not None:   # what it reads is a value of the type, and written back it reads the same
        from fswgen.reference.rapid.runtime import fmt_value
        if t in ("num", "dnum"):
            assert isinstance(v, float) and math.isfinite(v)
        if t == "num":
            assert read_value(fmt_value(v), t) == pytest.approx(v, rel=1e-5)


def test_strtoval_number_out_of_range_is_false(rapid):
    vc, _ = rapid("""
        VAR num n := 2;
        VAR bool ok := TRUE;
        PROC main()
          ok := StrToVal("1E39", n);
        ENDPROC""")
    assert vc.data("ok") is False and vc.data("n") == 2.0


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=30), st.text(max_size=10),
       st.sampled_from([0.0, 1.0, 2.0, 3.5, -1.0, 31.0, float("nan"), float("inf")]), st.booleans())
def test_string_functions_give_only_rapid_errors(s, chars, chpos, notin):
    from fswgen.reference.rapid import lib_text as T
    from fswgen.reference.rapid.errors import RapidRunError
    from fswgen.reference.rapid.runtime import ABSENT
    for call in (lambda: T.b_strfind(s, chpos, chars, True if notin else ABSENT),
                 lambda: T.b_strmatch(s, chpos, chars), lambda: T.b_strmemb(s, chpos, chars)):
        try:
            r = call()
        except RapidRunError:
            continue
        if isinstance(r, float):
            assert 1 <= r <= len(s) + 1
    assert T.b_strorder(s, chars, "abc") in (True, False)
    assert len(T.b_strmap(s, chars, s)) == len(s)


def test_bytetostr_every_byte_reads_back_in_its_format(rapid):
    # The manual's result table: decimal 1-3 digits, \Hex 2 characters 0-9 A-F, \Okt 3 characters
    # 0-7, \Bin 8 characters 0-1, \Char the character itself. Each string, read back in its base,
    # is the byte again (Python's int() is the independent reader).
    _, res = rapid("""
        PROC main()
          FOR b FROM 0 TO 255 DO
            TPWrite ByteToStr(b) + " " + ByteToStr(b\\Hex) + " " + ByteToStr(b\\Okt) + " " + ByteToStr(b\\Bin);
          ENDFOR
        ENDPROC""")
    assert len(res.tp_lines) == 256
    for b, line in enumerate(res.tp_lines):
        dec, hexa, okt, binary = line.split(" ")
        assert (int(dec), int(hexa, 16), int(okt, 8), int(binary, 2)) == (b, b, b, b)
        assert (len(hexa), len(okt), len(binary)) == (2, 3, 8) and hexa == hexa.upper()


def test_bytetostr_char_of_a_control_character_is_its_character_code(rapid):
    # \Char of a character that cannot be written (BEL, 7) is RAPID's character code format "\07"
    _, res = rapid("""
        PROC main()
          TPWrite ByteToStr(7\\Char);
          TPWrite ByteToStr(65\\Char);
          TPWrite "" \\Num:=StrLen(ByteToStr(7\\Char));
        ENDPROC""")
    assert res.tp_lines == ["\\07", "A", "3"]


def test_bytetostr_of_a_constant_is_computed_at_load(rapid):
    # a constant argument: the string is part of the loaded program, so a CONST may be initialised with it
    _, res = rapid("""
        CONST string hex := ByteToStr(255\\Hex);
        PROC main()
          TPWrite hex;
        ENDPROC""")
    assert res.tp_lines == ["FF"]


def test_bytetostr_takes_one_format_only(rapid):
    with pytest.raises(RapidSemanticError, match="exclude each other"):
        rapid("""
        PROC main()
          TPWrite ByteToStr(1\\Hex\\Bin);
        ENDPROC""")
