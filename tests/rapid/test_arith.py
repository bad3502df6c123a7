"""num is float32 after every operation; DIV/MOD; operator priority; built-in math."""
import math
import struct

import numpy as np
import pytest

from fswgen.reference.rapid import RapidRuntimeError

f32 = np.float32


def test_point_one_plus_point_two_is_float32(rapid):
    vc, _ = rapid("""
        VAR num x;
        VAR num y;
        PROC main()
          x := 0.1 + 0.2;
          y := 0.1;
          y := y + 0.2;
        ENDPROC""")
    want = float(f32(0.1) + f32(0.2))
    assert vc.data("x") == want == vc.data("y")
    assert want != 0.1 + 0.2          # float64 arithmetic would differ


def test_float32_integer_limit(rapid):
    vc, _ = rapid("""
        VAR num a := 16777216;
        VAR num b;
        VAR num c;
        PROC main()
          b := a + 1;
          c := a + 2;
        ENDPROC""")
    assert vc.data("b") == 16777216.0
    assert vc.data("c") == 16777218.0


def test_every_operation_rounds(rapid):
    # (1/3)*3 in float32 with rounding after each op, versus numpy float32 arithmetic
    vc, _ = rapid("""
        VAR num x;
        VAR num y;
        VAR num z;
        PROC main()
          x := 1 / 3 * 3;
          y := 1.1 * 1.1 - 1.21;
          z := Sqrt(2) * Sqrt(2);
        ENDPROC""")
    assert vc.data("x") == float(f32(1) / f32(3) * f32(3))
    assert vc.data("y") == float(f32(1.1) * f32(1.1) - f32(1.21))
    assert vc.data("z") == float(np.sqrt(f32(2)) * np.sqrt(f32(2)))


def test_literals_round_to_float32(rapid):
    vc, _ = rapid("""
        VAR num a := 3;
        VAR num b := 3.5;
        VAR num c := .5;
        VAR num d := 3E2;
        VAR num e := -245E-2;
        VAR num f := 9E+09;
        VAR num g := 0.1;
        PROC main()
        ENDPROC""")
    assert [vc.data(n) for n in "abcdef"] == [3.0, 3.5, 0.5, 300.0, float(f32(-2.45)),
                                              float(f32(9e9))]
    assert vc.data("g") == float(f32(0.1)) != 0.1


def test_div_mod(rapid):
    vc, _ = rapid("""
        VAR num q;
        VAR num r;
        VAR num nq;
        VAR num nr;
        VAR num pr;
        PROC main()
          q := 14 DIV 4;
          r := 14 MOD 4;
          nq := -7 DIV 2;
          nr := -7 MOD 2;
          pr := 7 MOD -2;
        ENDPROC""")
    # negative operands: truncation toward zero, remainder has the dividend's sign (C rule)
    assert (vc.data("q"), vc.data("r")) == (3.0, 2.0)
    assert (vc.data("nq"), vc.data("nr"), vc.data("pr")) == (-3.0, -1.0, 1.0)


@pytest.mark.parametrize("expr,err", [
    ("x / 0", "ERR_DIVZERO"), ("x DIV 0", "ERR_DIVZERO"), ("x MOD 0", "ERR_DIVZERO"),
    ("2.5 DIV x", "ERR_INT_NOTVAL"), ("x MOD 1.5", "ERR_INT_NOTVAL"),
])
def test_arith_errors_reach_handler(rapid, expr, err):
    vc, _ = rapid(f"""
        VAR num x := 4;
        VAR num got := 0;
        PROC main()
          x := {expr};
          got := -1;
        ERROR
          IF ERRNO = {err} got := 1;
          TRYNEXT;
        ENDPROC""")
    assert vc.data("got") == -1.0 and vc.data("x") == 4.0
    vc2, _ = rapid(f"""
        VAR num x := 4;
        VAR num got := 0;
        PROC main()
          x := {expr};
        ERROR
          IF ERRNO = {err} got := 1;
          RETURN;
        ENDPROC""")
    assert vc2.data("got") == 1.0


def test_uncaught_division_by_zero_message(rapid):
    with pytest.raises(RapidRuntimeError) as ei:
        rapid("""
            VAR num x := 0;
            PROC main()
              x := 1;
              x := 1 / (x - 1);
            ENDPROC""")
    # line 1 is the MODULE line the runner adds, line 2 the blank line after the quotes
    assert str(ei.value) == "t.mod:6: ERR_DIVZERO: division by zero"


def test_operator_priority(rapid):
    vc, _ = rapid("""
        VAR num a;
        VAR num b;
        VAR num c;
        VAR num d;
        VAR bool p;
        VAR bool q;
        VAR bool r;
        PROC main()
          a := 2 + 3 * 4;
          b := 2 * 3 + 4 * 5 - 6 / 2;
          c := -2 * 3 + 10 DIV 3 * 2;
          d := (2 + 3) * 4;
          p := 1 + 1 = 2 AND 3 < 4;
          q := TRUE OR FALSE AND FALSE;
          r := FALSE AND FALSE OR TRUE;
        ENDPROC""")
    assert [vc.data(n) for n in "abcd"] == [14.0, 23.0, 0.0, 20.0]
    assert vc.data("p") is True
    assert vc.data("q") is True          # AND binds tighter than OR
    assert vc.data("r") is True


def test_ambiguous_not_and_xor_are_rejected(rapid):
    from fswgen.reference.rapid import UnsupportedConstruct
    with pytest.raises(UnsupportedConstruct) as ei:
        rapid.load("VAR bool a;\nVAR bool b;\nPROC main()\n  a := NOT a AND b;\nENDPROC")
    assert str(ei.value).startswith("t.mod:5:")
    with pytest.raises(UnsupportedConstruct):
        rapid.load("VAR bool a;\nPROC main()\n  a := a OR a XOR a;\nENDPROC")
    # parenthesized forms are fine
    vc, _ = rapid("""
        VAR bool a := TRUE;
        VAR bool b := FALSE;
        VAR bool c;
        VAR bool d;
        PROC main()
          c := (NOT a) AND b;
          d := NOT (a AND b);
        ENDPROC""")
    assert vc.data("c") is False and vc.data("d") is True


def test_both_and_operands_are_evaluated(rapid):
    vc, _ = rapid("""
        VAR num n := 0;
        VAR bool r;
        FUNC bool Side()
          n := n + 1;
          RETURN TRUE;
        ENDFUNC
        PROC main()
          r := FALSE AND Side();
          r := TRUE OR Side();
        ENDPROC""")
    assert vc.data("n") == 2.0


def test_math_builtins_degrees_and_rounding(rapid):
    vc, _ = rapid("""
        VAR num s;
        VAR num c;
        VAR num t;
        VAR num a2;
        VAR num as;
        VAR num e;
        VAR num p;
        VAR num r1;
        VAR num r2;
        VAR num r3;
        VAR num tr;
        VAR num ab;
        PROC main()
          s := Sin(30);
          c := Cos(60);
          t := Tan(45);
          a2 := ATan2(1, -1);
          as := ASin(0.5);
          e := Exp(1);
          p := Pow(2, 10);
          r1 := Round(2.5);
          r2 := Round(0.3852138 \\Dec:=3);
          r3 := Round(-2.5);
          tr := Trunc(-2.7);
          ab := Abs(-3.25);
        ENDPROC""")

    def r(x):
        return struct.unpack("f", struct.pack("f", x))[0]
    x30 = r(30.0)
    assert vc.data("s") == r(math.sin(math.radians(x30)))
    assert vc.data("c") == r(math.cos(math.radians(60.0)))
    assert vc.data("t") == r(math.tan(math.radians(45.0)))
    assert vc.data("a2") == 135.0
    assert vc.data("as") == r(math.degrees(math.asin(0.5)))
    assert vc.data("e") == r(math.e)
    assert vc.data("p") == 1024.0
    assert vc.data("r1") == 3.0 and vc.data("r3") == -3.0     # half away from zero
    assert vc.data("r2") == r(0.385)
    assert vc.data("tr") == -2.0
    assert vc.data("ab") == 3.25


def test_min_max_irc5_only(rapid):
    from fswgen.reference.rapid import UnsupportedConstruct
    vc, _ = rapid("""
        VAR num a;
        VAR num b;
        PROC main()
          a := Min(3, -2);
          b := Max(3, -2);
        ENDPROC""")
    assert (vc.data("a"), vc.data("b")) == (-2.0, 3.0)
    with pytest.raises(UnsupportedConstruct) as ei:
        rapid.load("VAR num a;\nPROC main()\n  a := 1 + Max(3, 2);\nENDPROC", target="s4c")
    assert str(ei.value) == "t.mod:4:12: unsupported: Max is not available on target s4c"
    with pytest.raises(UnsupportedConstruct) as ei:
        rapid.load("VAR dnum d;\nPROC main()\nENDPROC", target="s4c")
    assert str(ei.value).startswith("t.mod:2:")


def test_dnum_is_double(rapid):
    vc, _ = rapid("""
        VAR dnum d := 16777216;
        VAR dnum e;
        VAR num n;
        PROC main()
          d := d + 1;
          e := 0.1;
          e := e + 0.2;
          n := d;
        ENDPROC""")
    assert vc.data("d") == 16777217.0
    assert vc.data("e") == 0.1 + 0.2
    assert vc.data("n") == 16777216.0     # assignment to num rounds to float32
