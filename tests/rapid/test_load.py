"""Parser, load-time checks, strings, files."""
from pathlib import Path

import pytest

from fswgen.reference.rapid import (RapidError, RapidSemanticError, RapidSyntaxError,
                                    UnsupportedConstruct, load_program, parse_module, run_file)
from fswgen.reference.rapid import ast as A

PROGRAMS = Path(__file__).parent / "programs"


def test_s4c_program_from_file(tmp_path):
    res = run_file(PROGRAMS / "s4c_header.mod", files_dir=tmp_path, target="s4c")
    want = "total=215\nflag TRUE\np[1,2.5,-3]\nmore\n"
    assert (tmp_path / "hdr.txt").read_text() == want
    assert res.files == {"hdr.txt": want}


def test_ast_positions_and_header():
    m = parse_module((PROGRAMS / "s4c_header.mod").read_text(), "h.mod")
    assert m.header and m.name == "HdrDemo" and m.attrs == ["SYSMODULE", "NOSTEPIN"]
    assert [(d.name, d.storage, d.scope, d.line) for d in m.decls] == [
        ("N", "CONST", "LOCAL", 8), ("total", "PERS", "TASK", 9), ("m", "VAR", None, 10),
        ("f", "VAR", None, 11)]
    fill = m.routines[0]
    assert fill.scope == "LOCAL" and fill.params[0].mode == "INOUT"
    assert fill.params[0].ndims == 3
    loop = fill.body[0]
    assert isinstance(loop, A.For) and (loop.line, loop.col) == (14, 5)
    main = m.routines[1]
    call = main.body[2]
    assert isinstance(call, A.ProcCall) and call.name == "Open"
    assert [(a.name, type(a.value).__name__) for a in call.args] == [
        (None, "StrLit"), ("File", "StrLit"), (None, "Name"), ("Write", "NoneType")]


@pytest.mark.parametrize("src,msg", [
    ("MODULE m\nPROC main()\n  x := ;\nENDPROC\nENDMODULE",
     "f.mod:3:8: syntax error: unexpected ';', expected "),
    ("MODULE m\nPROC main()\n  IF x THEN\n  ENDPROC\nENDMODULE",
     "f.mod:4:3: syntax error: unexpected 'ENDPROC', expected "),
    ("MODULE m\nPROC main()\n  x := 1 # 2;\nENDPROC\nENDMODULE",
     "f.mod:3:10: syntax error: unexpected character '#'"),
    ("MODULE m\nPROC main()\n  TPWrite \"a\\q\";\nENDPROC\nENDMODULE",
     "f.mod:3:13: syntax error: bad escape in string"),
    ("MODULE m\nPROC main()\nENDPROC\n",
     "f.mod:4:1: syntax error: unexpected end of file"),
    ("MODULE m\nPROC main()\n  x := a < b < c;\nENDPROC\nENDMODULE",
     "f.mod:3:14: syntax error: comparison operators do not chain"),
])
def test_syntax_errors(src, msg):
    with pytest.raises(RapidSyntaxError) as ei:
        load_program(src, "f.mod")
    s = str(ei.value)
    assert s.startswith(msg) and "\n" not in s


@pytest.mark.parametrize("body,msg", [
    ("PROC main()\n  x := 1;\nENDPROC", "t.mod:3:3: semantic error: undeclared identifier 'x'"),
    ("CONST num c := 1;\nPROC main()\n  c := 2;\nENDPROC",
     "t.mod:4:3: semantic error: cannot change constant 'c'"),
    ("PROC main()\n  Foo 1;\nENDPROC", "t.mod:3:3: semantic error: unknown procedure 'Foo'"),
    ("PROC p(num a)\nENDPROC\nPROC main()\n  p 1, 2;\nENDPROC",
     "t.mod:5:3: semantic error: wrong number of arguments to p: expected 1, got 2"),
    ("VAR num x;\nPROC main()\n  x := Sqrt(1, 2);\nENDPROC",
     "t.mod:4:8: semantic error: wrong number of arguments to Sqrt: expected 1, got 2"),
    ("VAR num x;\nPROC main()\n  x := \"s\";\nENDPROC",
     "t.mod:4:8: semantic error: type mismatch: expected num, got string"),
    ("VAR num x;\nPROC main()\n  MoveL x, v100, fine, tool0 \\Foo:=1;\nENDPROC",
     "t.mod:4:30: semantic error: MoveL has no optional parameter \\Foo"),
    ("VAR num x;\nPROC main()\n  x := v100.speed;\nENDPROC",
     "t.mod:4:8: semantic error: speeddata has no component 'speed'"),
    ("PROC main()\n  RETRY;\nENDPROC",
     "t.mod:3:3: semantic error: RETRY is only allowed in an ERROR handler"),
    ("VAR intnum t;\nPROC main()\n  CONNECT t WITH nosuch;\nENDPROC",
     "t.mod:4:18: semantic error: unknown trap routine 'nosuch'"),
    ("VAR num a{2} := [1, 2, 3];\nPROC main()\nENDPROC",
     "t.mod:2:17: semantic error: aggregate has 3 elements, array dimension is 2"),
    ("PROC main()\n  TPWrite \"" + "x" * 81 + "\";\nENDPROC",
     "t.mod:3:11: semantic error: string literal of 81 characters (max 80)"),
    ("VAR num x;\nPROC main()\nENDPROC\nPROC main()\nENDPROC",
     "t.mod:5:6: semantic error: 'main' is declared twice"),
])
def test_semantic_errors(rapid, body, msg):
    with pytest.raises(RapidSemanticError) as ei:
        rapid.load(body)
    assert str(ei.value) == msg
    assert isinstance(ei.value, RapidSyntaxError) and isinstance(ei.value, RapidError)


@pytest.mark.parametrize("body,msg", [
    # GOTO and RECORD are supported (tests/rapid/test_records_goto.py)
    ("ALIAS num mynum;\nPROC main()\nENDPROC", "t.mod:2:1: unsupported: ALIAS declarations are not supported"),
])
def test_unsupported(rapid, body, msg):
    with pytest.raises(UnsupportedConstruct) as ei:
        rapid.load(body)
    assert str(ei.value) == msg


def test_string_escapes_and_limit(rapid):
    vc, res = rapid(r'''
        VAR string s;
        VAR string a := "0123456789012345678901234567890123456789";
        VAR num err := 0;
        PROC main()
          s := "say ""hi"" \\ \41\7a";
          TPWrite s;
          TPWrite "len" \Num:=StrLen(s);
          TPWrite StrPart("abcdef", 2, 3);
          s := a + a;
          TPWrite "80 ok" \Num:=StrLen(s);
          s := s + "!";
          TPWrite "not reached";
        ERROR
          IF ERRNO = ERR_STRTOOLNG err := 1;
          TRYNEXT;
        ENDPROC''')
    assert res.tp_lines[0] == 'say "hi" \\ Az'
    assert res.tp_lines[1:] == ["len13", "bcd", "80 ok80", "not reached"]
    assert vc.data("err") == 1.0 and len(vc.data("s")) == 80


@pytest.mark.parametrize("val,dec,want", [
    ("0.125", 2, "0.13"),      # exact tie in binary: half away from zero
    ("-0.125", 2, "-0.13"),
    ("2.5", 0, "3"), ("-2.5", 0, "-3"), ("1.5", 0, "2"),
    ("1.005", 2, "1.00"),      # float32(1.005) = 1.00499999523...
    ("0.38521", 3, "0.385"),
    ("123456", 2, "123456.00"),
    ("-0.001", 2, "0.00"),     # no sign on a zero result (unverified choice)
    ("0.1", 9, "0.100000001"),  # the float32 value's decimal expansion
])
def test_numtostr(rapid, val, dec, want):
    _, res = rapid(f"VAR num x := {val};\nPROC main()\n  TPWrite NumToStr(x, {dec});\n"
                   f"  TPWrite NumToStr({val}, {dec});\nENDPROC")
    assert res.tp_lines == [want, want]


def test_numtostr_matches_decimal_reference(rapid):
    import random
    from decimal import ROUND_HALF_UP, Decimal
    import numpy as np
    rnd = random.Random(1)
    vals = [float(np.float32(rnd.uniform(-1000, 1000))) for _ in range(200)]
    vals += [k / 8 for k in range(-40, 40)]     # many exact ties
    body = "".join(f"  TPWrite NumToStr({v!r}, {k % 4});\n" for k, v in enumerate(vals))
    _, res = rapid("PROC main()\n" + body + "ENDPROC")
    for k, (v, got) in enumerate(zip(vals, res.tp_lines)):
        v32 = float(np.float32(v))
        d = k % 4
        ref = f"{Decimal(v32).quantize(Decimal(1).scaleb(-d), rounding=ROUND_HALF_UP):f}"
        if ref.startswith("-") and not ref.strip("-0."):
            ref = ref[1:]
        assert got == ref, (v, d)


def test_valtostr_and_tpwrite_formats(rapid):
    _, res = rapid("""
        VAR pos p := [1, 2.5, -3];
        VAR bool b := TRUE;
        PROC main()
          TPWrite ValToStr(p);
          TPWrite ValToStr(b);
          TPWrite ValToStr(0.1);
          TPWrite ValToStr(1/3);
          TPWrite "b=" \\Bool:=b;
          TPWrite "p=" \\Pos:=p;
        ENDPROC""")
    assert res.tp_lines == ["[1,2.5,-3]", "TRUE", "0.1", "0.333333", "b=TRUE", "p=[1,2.5,-3]"]


def test_file_errors(rapid):
    vc, res = rapid("""
        VAR iodev f;
        VAR num e1;
        VAR num e2;
        VAR num e3;
        PROC main()
          Open "NOPE:" \\File:="x.txt", f \\Write;
          Write f, "closed";
          Open "HOME:" \\File:="sub/none/x.txt", f \\Write;
          Open "HOME:" \\File:="ok.txt", f \\Write;
          Write f, "line";
          Close f;
        ERROR
          IF ERRNO = ERR_FILEOPEN AND e1 = 0 THEN
            e1 := 1;
          ELSEIF ERRNO = ERR_FILEACC THEN
            e2 := 1;
          ELSEIF ERRNO = ERR_FILEOPEN THEN
            e3 := 1;
          ENDIF
          TRYNEXT;
        ENDPROC""", files=True)
    assert (vc.data("e1"), vc.data("e2"), vc.data("e3")) == (1.0, 1.0, 1.0)
    assert res.files == {"ok.txt": "line\n"}
    assert (rapid.tmp_path / "ok.txt").read_text() == "line\n"


def test_files_in_memory_without_files_dir(rapid):
    _, res = rapid("""
        VAR iodev f;
        PROC main()
          Open "HOME:" \\File:="log.csv", f \\Write;
          FOR i FROM 1 TO 3 DO
            Write f, NumToStr(i / 4, 2) + ";" \\NoNewLine;
          ENDFOR
          Close f;
        ENDPROC""")
    assert res.files == {"log.csv": "0.25;0.50;0.75;"}
