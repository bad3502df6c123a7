"""Handlers around conditions, records, parameter alternatives, correction mode, speed."""

import pytest

from fswgen.reference.rapid import Hooks, RapidSemanticError, VirtualController


def test_trynext_skips_compound_statements_whose_condition_fails(rapid):
    vc, res = rapid("""
        VAR num z := 0;
        VAR num n := 0;
        PROC main()
          IF 1 / z > 0 THEN
            TPWrite "if-then";
          ELSE
            TPWrite "if-else";
          ENDIF
          WHILE 1 / z > 0 DO
            TPWrite "while";
          ENDWHILE
          FOR i FROM 1 TO 1 / z DO
            TPWrite "for";
          ENDFOR
          TEST 1 / z
          DEFAULT:
            TPWrite "test";
          ENDTEST
          TPWrite "end" \\Num:=n;
        ERROR
          n := n + 1;
          TRYNEXT;
        ENDPROC""")
    assert res.tp_lines == ["end4"]


def test_retry_reevaluates_a_condition(rapid):
    _, res = rapid("""
        VAR num z := 0;
        PROC main()
          IF 1 / z > 0.5 THEN
            TPWrite "big";
          ELSEIF 1 / (z - 1) > 0 THEN
            TPWrite "never";
          ELSE
            TPWrite "small";
          ENDIF
        ERROR
          z := z + 1;
          RETRY;
        ENDPROC""")
    # z=0: error in IF condition -> z=1, retry: 1/1 > 0.5 -> "big"
    assert res.tp_lines == ["big"]


def test_func_return_from_handler(rapid):
    vc, _ = rapid("""
        VAR num r;
        FUNC num SafeInv(num x)
          RETURN 1 / x;
        ERROR
          RETURN 0;
        ENDFUNC
        PROC main()
          r := SafeInv(0) + SafeInv(4);
        ENDPROC""")
    assert vc.data("r") == 0.25


def test_nested_record_aggregates_and_fields(rapid):
    vc, _ = rapid("""
        PERS tooldata tg := [TRUE, [[0, 0, 150], [1, 0, 0, 0]], [2.5, [0, 0, 50], [1, 0, 0, 0], 0, 0, 0]];
        VAR wobjdata wo := [FALSE, TRUE, "", [[10, 20, 30], [1, 0, 0, 0]], [[0, 0, 0], [1, 0, 0, 0]]];
        VAR speeddata vs := [5, 500, 5000, 1000];
        VAR zonedata zd;
        VAR pose ps{2};
        VAR num x;
        PROC main()
          tg.tframe.trans.z := tg.tframe.trans.z + tg.tload.cog.z;
          ps{2}.trans := wo.uframe.trans;
          ps{1} := ps{2};
          ps{1}.rot.q4 := 7;
          zd := z10;
          x := vs.v_tcp + v100.v_tcp + tool0.tload.mass * 1000 + zd.pzone_tcp;
        ENDPROC""")
    assert vc.data("tg")[1][0] == [0.0, 0.0, 200.0]
    assert vc.data("ps")[1] == [[10.0, 20.0, 30.0], [0.0, 0.0, 0.0, 0.0]]
    assert vc.data("ps")[0] == [[10.0, 20.0, 30.0], [0.0, 0.0, 0.0, 7.0]]
    assert vc.data("x") == 5 + 100 + 1 + 10
    assert vc.data("zd")[0] is False


def test_predefined_data_is_not_changed_through_copies(rapid):
    vc, _ = rapid("""
        VAR speeddata s;
        PROC Slow(speeddata v)
          v.v_tcp := 1;
        ENDPROC
        PROC main()
          s := v100;
          s.v_tcp := 7;
          Slow v100;
        ENDPROC""")
    assert vc.data("s")[0] == 7.0
    with pytest.raises(RapidSemanticError, match="cannot change constant 'v100'"):
        rapid.load("PROC main()\n  v100.v_tcp := 1;\nENDPROC")


def test_parameter_alternatives_and_present_on_byref(rapid):
    vc, res = rapid("""
        VAR num g := 1;
        PROC P(\\num a | num b, \\INOUT num c)
          IF Present(a) TPWrite "a" \\Num:=a;
          IF Present(b) TPWrite "b" \\Num:=b;
          IF Present(c) c := c + 1;
        ENDPROC
        PROC main()
          P \\a:=1;
          P \\b:=2 \\c:=g;
          P;
        ENDPROC""")
    assert res.tp_lines == ["a1", "b2"] and vc.data("g") == 2.0
    with pytest.raises(RapidSemanticError, match=r"\\b and \\a exclude each other"):
        rapid.load("PROC P(\\num a | num b)\nENDPROC\nPROC main()\n  P \\a:=1 \\b:=2;\nENDPROC")


def test_absent_optional_parameter_read_is_an_error(rapid):
    from fswgen.reference.rapid import RapidRuntimeError
    with pytest.raises(RapidRuntimeError, match="ERR_NOTPRES"):
        rapid("PROC P(\\num a)\n  TPWrite \"\" \\Num:=a;\nENDPROC\nPROC main()\n  P;\nENDPROC")


def test_incremental_correction_mode(rapid):
    got = []
    src = """
        VAR corrdescr cd;
        VAR pos d := [0, 0, 1];
        PROC main()
          CorrCon cd;
          CorrWrite cd, d;
          CorrWrite cd, d;
          TPWrite "" \\Pos:=CorrRead();
          CorrClear;
          TPWrite "" \\Pos:=CorrRead();
        ENDPROC"""
    _, res = rapid(src, hooks=Hooks(corr_write=lambda x, y, z, t: got.append(z)))
    assert res.tp_lines == ["[0,0,1]", "[0,0,0]"] and got == [1.0, 1.0]
    _, res = rapid(src, corr_mode="incremental")
    assert res.tp_lines == ["[0,0,2]", "[0,0,0]"]


def test_600_traps_each_run_once_in_simulated_time(rapid):
    # The speed of this run is measured by benchmarks/interpreter.py (and _bench); here what it
    # does: 600 traps of the 0.1 s timer in the 60 s waited, one log line each, and no trap runs
    # more statements than its body has lines (it has no loop), so nothing runs twice.
    from fswgen.reference.rapid._bench import BENCH_MOD
    prog = rapid.load(BENCH_MOD.replace("NTRAPS", "600"), "bench.mod")
    vc = VirtualController(prog, files_dir=rapid.tmp_path, signals={"ai_force": "ai"},
                           hooks=Hooks(analog_input=lambda n, t: 400.0 + t))
    res = vc.run()
    assert res.traps_run == {"ctl": 600}
    assert res.files["bench.csv"].count("\n") == 600
    assert res.end_time_s == pytest.approx(60.0)
    body = BENCH_MOD.split("TRAP ctl", 1)[1].split("ENDTRAP", 1)[0]
    trap_lines = sum(1 for ln in body.splitlines() if ln.strip())
    assert 600 <= res.statements <= 600 * trap_lines + 10


def test_traps_run_dict_and_end_time(rapid):
    _, res = rapid("""
        VAR intnum a;
        VAR intnum b;
        TRAP ta
        ENDTRAP
        TRAP tb
        ENDTRAP
        PROC main()
          CONNECT a WITH ta;
          CONNECT b WITH tb;
          ITimer 0.2, a;
          ITimer 0.3, b;
          WaitTime 0.9;
        ENDPROC""")
    assert res.traps_run == {"ta": 4, "tb": 3} and res.end_time_s == 0.9


def test_optional_param_passed_on_by_reference(rapid):
    _, res = rapid("""
        PROC Inc(INOUT num x)
          x := x + 1;
        ENDPROC
        PROC P(\\num a)
          IF Present(a) THEN
            Inc a;
            TPWrite "a" \\Num:=a;
          ELSE
            TPWrite "none";
          ENDIF
        ENDPROC
        PROC main()
          P \\a:=4;
          P;
        ENDPROC""")
    assert res.tp_lines == ["a5", "none"]


def test_local_intnum_and_trap_writing_a_referenced_global(rapid):
    vc, res = rapid("""
        VAR num shared := 0;
        TRAP tr
          shared := shared + 1;
        ENDTRAP
        PROC Watch(INOUT num s)
          WaitTime 0.45;
          TPWrite "seen" \\Num:=s;
          s := s + 100;
        ENDPROC
        PROC main()
          VAR intnum ti;
          CONNECT ti WITH tr;
          ITimer 0.1, ti;
          Watch shared;
          IDelete ti;
        ENDPROC""")
    # the INOUT parameter is a reference: it sees the trap's 4 increments
    assert res.tp_lines == ["seen4"] and vc.data("shared") == 104.0
