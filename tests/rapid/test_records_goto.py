"""RECORD declarations, GOTO and labels, conditional arguments \\A?B.

Expected behaviour from ABB's texts as DESIGN.md lists them: a RECORD declares a new value data type
whose components are data of value types (accessed as name.component, written as an aggregate [...]);
records compare with = and <> (equal for equal components); GOTO goes on at a label of the same routine,
into an IF/TEST branch only from that branch and into a FOR/WHILE only from inside it; \\A?B passes the
caller's optional parameter B to the callee's optional parameter A when B is present, else leaves A absent.
"""
from __future__ import annotations

import pytest

from fswgen.reference.rapid import RapidRuntimeError, RapidSemanticError, UnsupportedConstruct, load_program


def out(rapid, src, **kw):
    return rapid(src, **kw)[1].tp_lines


RECS = """
RECORD part
  string name;
  num mass;
  pos cog;
ENDRECORD
RECORD tray
  part first;
  num count;
ENDRECORD
"""


def test_record_components_defaults_and_aggregates(rapid):
    lines = out(rapid, RECS + """
        CONST part bolt := ["bolt", 0.5, [1, 2, 3]];
        VAR part p;
        VAR tray t := [["nut", 0.25, [0, 0, 7]], 2];
        PROC main()
          TPWrite "default '" + p.name + "'" \\Num:=p.mass;
          p := bolt;
          p.cog.y := p.cog.y + 10;
          TPWrite p.name \\Pos:=p.cog;
          TPWrite t.first.name \\Num:=t.first.cog.z * t.count;
        ENDPROC""")
    assert lines == ["default ''0", "bolt[1,12,3]", "nut14"]


def test_arrays_of_records_parameters_functions(rapid):
    lines = out(rapid, RECS + """
        VAR part parts{3};
        PROC heavier(INOUT part q)
          q.mass := q.mass * 2;
        ENDPROC
        PROC show(part q)
          q.mass := -1;
          TPWrite q.name \\Num:=q.mass;
        ENDPROC
        FUNC part made(string n, num m)
          VAR part r;
          r.name := n;
          r.mass := m;
          RETURN r;
        ENDFUNC
        PROC main()
          parts{2} := made("pin", 1.5);
          heavier parts{2};
          show parts{2};
          TPWrite "after show" \\Num:=parts{2}.mass;
          TPWrite "dim" \\Num:=Dim(parts, 1);
        ENDPROC""")
    # an IN parameter is a copy for the routine: show's change does not reach parts{2}
    assert lines == ["pin-1", "after show3", "dim3"]


def test_record_equality_compares_every_component(rapid):
    lines = out(rapid, RECS + """
        VAR part a := ["x", 1, [1, 2, 3]];
        VAR part b := ["x", 1, [1, 2, 3]];
        PROC main()
          IF a = b TPWrite "equal";
          b.cog.z := 4;
          IF a <> b TPWrite "differ";
        ENDPROC""")
    assert lines == ["equal", "differ"]


def test_records_across_modules_and_local_records():
    lib = ("MODULE Lib\n  RECORD pair\n    num a;\n    num b;\n  ENDRECORD\n"
           "  LOCAL RECORD hidden\n    num z;\n  ENDRECORD\nENDMODULE\n")
    main = ("MODULE M\n  VAR pair p := [1, 2];\n  PROC main()\n    TPWrite \"\" \\Num:=p.a + p.b;\n"
            "  ENDPROC\nENDMODULE\n")
    from fswgen.reference.rapid import VirtualController
    prog = load_program([(main, "m.mod"), (lib, "lib.mod")])
    assert VirtualController(prog).run().tp_lines == ["3"]
    bad = "MODULE M\n  VAR hidden h;\n  PROC main()\n  ENDPROC\nENDMODULE\n"
    with pytest.raises(RapidSemanticError, match=r"m.mod:2:\d+: semantic error: unknown data type 'hidden'"):
        load_program([(bad, "m.mod"), (lib, "lib.mod")])


@pytest.mark.parametrize("body, msg", [
    ("RECORD r\n  num a;\n  num A;\nENDRECORD", "component 'A' declared twice in r"),
    ("RECORD r\n  r inner;\nENDRECORD", "record r contains itself"),
    ("RECORD r\n  s x;\nENDRECORD\nRECORD s\n  r y;\nENDRECORD", "contains itself"),
    ("RECORD r\n  iodev d;\nENDRECORD", "a record component cannot be of type iodev"),
    ("RECORD r\n  nosuch d;\nENDRECORD", "unknown data type 'nosuch'"),
    ("RECORD pos\n  num a;\nENDRECORD", "'pos' is the name of a predefined data type"),
    ("RECORD r\n  num a;\nENDRECORD\nRECORD r\n  num b;\nENDRECORD", "record type 'r' is also declared at"),
    ("RECORD r\n  num a;\nENDRECORD\nVAR num r;", "'r' is the name of a data type"),
    ("RECORD r\n  num a;\n  num b;\nENDRECORD\nVAR r x := [1];", "aggregate has 1 components, r has 2"),
    ("RECORD r\n  num a;\nENDRECORD\nVAR r x;\nPROC main()\n  x.b := 1;\nENDPROC", "r has no component 'b'"),
])
def test_bad_records_are_refused_at_load(rapid, body, msg):
    with pytest.raises(RapidSemanticError) as e:
        rapid.load(body)
    assert msg in str(e.value)


def test_dnum_record_component_is_irc5_only(rapid):
    with pytest.raises(UnsupportedConstruct, match="dnum is not available on target s4c"):
        rapid.load("RECORD r\n  dnum a;\nENDRECORD", target="s4c")


# ------------------------------------------------------------------ GOTO and labels
def test_goto_backward_forward_and_out_of_loops(rapid):
    lines = out(rapid, """
        VAR num n;
        PROC main()
        again:
          n := n + 1;
          IF n < 3 GOTO again;
          TPWrite "n=" \\Num:=n;
          FOR i FROM 1 TO 10 DO
            WHILE TRUE DO
              IF i = 2 GOTO out;
              TPWrite "i=" \\Num:=i;
              GOTO next;
            ENDWHILE
          next:
          ENDFOR
        out:
          TPWrite "out";
          GOTO done;
          TPWrite "skipped";
        done:
        ENDPROC""")
    assert lines == ["n=3", "i=1", "out"]


def test_goto_inside_a_branch_to_a_label_of_the_same_branch(rapid):
    lines = out(rapid, """
        PROC main()
          TEST 2
          CASE 2:
            GOTO l2;
            TPWrite "no";
          l2:
            TPWrite "case 2";
          ENDTEST
        ENDPROC""")
    assert lines == ["case 2"]


@pytest.mark.parametrize("body, msg", [
    ("PROC main()\n  GOTO l;\n  IF TRUE THEN\n  l:\n  ENDIF\nENDPROC", "the label at line 5 is inside an IF"),
    ("PROC main()\n  IF TRUE THEN\n    GOTO l;\n  ELSE\n  l:\n  ENDIF\nENDPROC", "GOTO l: the label at line 6"),
    ("PROC main()\n  GOTO l;\n  WHILE FALSE DO\n  l:\n  ENDWHILE\nENDPROC", "the label at line 5"),
    ("PROC main()\n  GOTO nowhere;\nENDPROC", "GOTO nowhere: no label 'nowhere' in main"),
    ("PROC main()\nl:\nl:\nENDPROC", "label 'l' is declared twice in main"),
    ("PROC other()\nl:\nENDPROC\nPROC main()\n  GOTO l;\nENDPROC", "no label 'l' in main"),
    ("PROC main()\nl:\n  RAISE 1;\nERROR\n  GOTO l;\nENDPROC", "GOTO l: the label at line 3"),
])
def test_goto_into_a_block_or_another_routine_is_refused(rapid, body, msg):
    with pytest.raises(RapidSemanticError) as e:
        rapid.load(body)
    assert msg in str(e.value)


def test_a_goto_loop_without_a_wait_is_a_busy_loop(rapid):
    with pytest.raises(RapidRuntimeError, match="ERR_BUSYLOOP"):
        rapid("PROC main()\nl:\n  GOTO l;\nENDPROC", max_statements_without_wait=1000)


def test_goto_in_a_routine_with_an_error_handler(rapid):
    lines = out(rapid, """
        VAR num k;
        VAR num x;
        PROC main()
        top:
          k := k + 1;
          x := 1 / (k - 1);
          IF k < 3 GOTO top;
          TPWrite "k=" \\Num:=k;
        ERROR
          TPWrite "err";
          TRYNEXT;
        ENDPROC""")
    assert lines == ["err", "k=3"]


def test_a_routine_without_labels_compiles_as_before(rapid):
    prog = rapid.load("PROC main()\n  WHILE TRUE DO\n    WaitTime 1;\n  ENDWHILE\nENDPROC")
    assert "_g" not in prog.source and "_GOTO" not in prog.source


# ------------------------------------------------------------------ conditional arguments
COND = """
    VAR num g := 5;
    PROC callee(\\num n, \\switch loud, \\INOUT num acc)
      IF Present(n) THEN
        TPWrite "n=" \\Num:=n;
      ELSE
        TPWrite "no n";
      ENDIF
      IF Present(loud) TPWrite "loud";
      IF Present(acc) acc := acc + 1;
    ENDPROC
    PROC caller(\\num x, \\switch sw, \\INOUT num a)
      callee \\n?x \\loud?sw \\acc?a;
      TPWrite "tp" \\Num?x;
    ENDPROC
"""


def test_conditional_arguments_pass_presence_on(rapid):
    lines = out(rapid, COND + """
        PROC main()
          caller;
          caller \\x:=3 \\sw \\a:=g;
          TPWrite "g=" \\Num:=g;
        ENDPROC""")
    assert lines == ["no n", "tp", "n=3", "loud", "tp3", "g=6"]


def test_conditional_argument_to_a_builtin_wait(rapid):
    lines = out(rapid, """
        PROC w(\\num t)
          WaitUntil FALSE \\MaxTime?t \\PollRate:=0.5;
        ERROR
          TPWrite "timeout";
          RETURN;
        ENDPROC
        PROC main()
          w \\t:=1;
          TPWrite "1 s";
        ENDPROC""", max_time_s=10)
    assert lines == ["timeout", "1 s"]


@pytest.mark.parametrize("body, msg", [
    ("PROC p(\\num a)\nENDPROC\nPROC main()\n  VAR num b;\n  p \\a?b;\nENDPROC", "'b' is not an optional parameter"),
    ("PROC p(\\num a)\nENDPROC\nPROC q(\\string s)\n  p \\a?s;\nENDPROC", "'s' is string, \\a is num"),
    ("PROC p(\\INOUT num a)\nENDPROC\nPROC q(\\num s)\n  p \\a?s;\nENDPROC", "needs a parameter passed by reference"),
    ("PROC p(\\num a)\nENDPROC\nPROC q(\\switch s)\n  p \\a?s;\nENDPROC", "'s' is a switch and \\a takes a value"),
])
def test_bad_conditional_arguments(rapid, body, msg):
    with pytest.raises(RapidSemanticError) as e:
        rapid.load(body)
    assert msg in str(e.value)


def test_labels_deep_in_loops_past_pythons_block_limit_are_a_one_line_load_error(rapid):
    body = "".join("  " * i + "WHILE FALSE DO\n" + "  " * i + f"l{i}:\n" for i in range(12))
    body += "".join("  " * i + "ENDWHILE\n" for i in reversed(range(12)))
    with pytest.raises(RapidSemanticError, match="nesting too deep: the statement is too complex"):
        rapid.load("PROC main()\n" + body + "ENDPROC")
