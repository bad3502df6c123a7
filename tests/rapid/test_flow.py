"""Statements, routines, parameters, ERROR handlers."""
import pytest

from fswgen.reference.rapid import RapidRuntimeError, VirtualController


def test_for_step_and_default_step(rapid):
    _, res = rapid("""
        PROC main()
          FOR i FROM 3 TO 1 STEP -1 DO
            TPWrite "a" \\Num:=i;
          ENDFOR
          FOR j FROM 1 TO 7 STEP 3 DO
            TPWrite "b" \\Num:=j;
          ENDFOR
          FOR k FROM 2 TO 1 DO
            TPWrite "c" \\Num:=k;
          ENDFOR
          FOR m FROM 1 TO 0 STEP 1 DO
            TPWrite "never";
          ENDFOR
        ENDPROC""")
    # without STEP the step is -1 when FROM > TO (manual's description, unverified)
    assert res.tp_lines == ["a3", "a2", "a1", "b1", "b4", "b7", "c2", "c1"]


def test_for_variable_is_read_only(rapid):
    from fswgen.reference.rapid import RapidSemanticError
    with pytest.raises(RapidSemanticError, match="FOR loop variable 'i' cannot be changed"):
        rapid.load("PROC main()\n  FOR i FROM 1 TO 2 DO\n    i := 3;\n  ENDFOR\nENDPROC")


def test_while_if_elseif_compact_if(rapid):
    _, res = rapid("""
        VAR num n := 0;
        PROC main()
          WHILE n < 6 DO
            n := n + 1;
            IF n = 1 THEN
              TPWrite "one";
            ELSEIF n = 2 OR n = 3 THEN
              TPWrite "two-three";
            ELSE
              TPWrite "more" \\Num:=n;
            ENDIF
            IF n = 5 TPWrite "five";
          ENDWHILE
        ENDPROC""")
    assert res.tp_lines == ["one", "two-three", "two-three", "more4", "more5", "five", "more6"]


def test_test_case_multiple_values_and_default(rapid):
    _, res = rapid("""
        PROC main()
          FOR i FROM 1 TO 5 DO
            TEST i
            CASE 1, 2:
              TPWrite "low" \\Num:=i;
            CASE 3:
              TPWrite "three";
            DEFAULT:
              TPWrite "other" \\Num:=i;
            ENDTEST
          ENDFOR
          TEST "b"
          CASE "a":
            TPWrite "A";
          CASE "b", "c":
            TPWrite "BC";
          ENDTEST
        ENDPROC""")
    assert res.tp_lines == ["low1", "low2", "three", "other4", "other5", "BC"]


def test_func_inout_optional_present_switch(rapid):
    vc, res = rapid("""
        VAR num g := 1;
        VAR num arr{3} := [1, 2, 3];
        VAR pos p := [1, 2, 3];
        FUNC num Sc(INOUT num acc, num k, \\num off, \\switch neg)
          acc := acc + k;
          IF Present(off) THEN
            acc := acc + off;
          ENDIF
          IF Present(neg) THEN
            RETURN -acc;
          ENDIF
          RETURN acc;
        ENDFUNC
        PROC Bump(INOUT num x)
          x := x * 10;
        ENDPROC
        PROC main()
          VAR num loc := 5;
          VAR num r;
          r := Sc(g, 2);
          TPWrite "r" \\Num:=r;
          r := Sc(g, 2 \\off:=100);
          TPWrite "r" \\Num:=r;
          r := Sc(loc, 1 \\neg);
          TPWrite "r" \\Num:=r;
          TPWrite "loc" \\Num:=loc;
          Bump arr{2};
          Bump p.z;
          Bump loc;
          TPWrite "loc" \\Num:=loc;
        ENDPROC""")
    assert res.tp_lines == ["r3", "r105", "r-6", "loc6", "loc60"]
    assert vc.data("g") == 105.0
    assert vc.data("arr") == [1.0, 20.0, 3.0]
    assert vc.data("p") == [1.0, 2.0, 30.0]


def test_in_parameter_is_a_copy(rapid):
    vc, _ = rapid("""
        VAR pos p := [1, 2, 3];
        VAR num a{2} := [7, 8];
        PROC Ch(pos q, num b{*})
          q.x := 99;
          b{1} := 99;
        ENDPROC
        PROC main()
          Ch p, a;
        ENDPROC""")
    assert vc.data("p") == [1.0, 2.0, 3.0] and vc.data("a") == [7.0, 8.0]


def test_array_bounds_error_in_handler(rapid):
    vc, res = rapid("""
        VAR num a{3} := [1, 2, 3];
        VAR num m{2,3} := [[1, 2, 3], [4, 5, 6]];
        VAR num k := 4;
        VAR num got := 0;
        VAR num v;
        PROC main()
          v := m{2, 3};
          TPWrite "m" \\Num:=v;
          v := a{k};
          TPWrite "after";
        ERROR
          IF ERRNO = ERR_OUTOFBND THEN
            got := got + 1;
            k := 1;
            RETRY;
          ENDIF
        ENDPROC""")
    assert res.tp_lines == ["m6", "after"]
    assert vc.data("got") == 1.0 and vc.data("v") == 1.0


def test_array_index_must_be_integer(rapid):
    with pytest.raises(RapidRuntimeError, match="ERR_INT_NOTVAL"):
        rapid("""
            VAR num a{3};
            VAR num k := 1.5;
            PROC main()
              a{k} := 1;
            ENDPROC""")


def test_assign_whole_arrays_and_records(rapid):
    vc, _ = rapid("""
        VAR num a{3};
        VAR num m{2,2};
        VAR robtarget t;
        VAR robtarget u;
        PROC main()
          a := [1, 2, 3];
          m := [[1, 2], [3, 4]];
          m{2,1} := m{1,2} * 10;
          t := [[1,2,3],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
          u := Offs(t, 10, 20, 30);
          u.rot.q1 := 0.5;
          t.trans := u.trans;
        ENDPROC""")
    assert vc.data("a") == [1.0, 2.0, 3.0]
    assert vc.data("m") == [[1.0, 2.0], [20.0, 4.0]]
    assert vc.data("u")[0] == [11.0, 22.0, 33.0] and vc.data("u")[1][0] == 0.5
    assert vc.data("t")[0] == [11.0, 22.0, 33.0] and vc.data("t")[1][0] == 1.0


def test_dim(rapid):
    _, res = rapid("""
        VAR num m{2,5,3};
        PROC Show(num a{*,*,*})
          TPWrite "" \\Num:=Dim(a, 1) * 100 + Dim(a, 2) * 10 + Dim(a, 3);
        ENDPROC
        PROC main()
          Show m;
        ENDPROC""")
    assert res.tp_lines == ["253"]


_PROPAGATION = """
        VAR num d := 0;
        VAR num tries := 0;
        FUNC num Inv(num x)
          RETURN 1 / x;
        ENDFUNC
        PROC Inner()
          RAISE 55;
        ERROR
          TPWrite "inner" \\Num:=ERRNO;
          RAISE;
        ENDPROC
        PROC main()
          VAR num r;
          r := Inv(d);
          TPWrite "r" \\Num:=r;
          r := 1 / d;
          TPWrite "skipped?";
          Inner;
          TPWrite "end";
        ERROR
          tries := tries + 1;
          IF ERRNO = ERR_DIVZERO AND tries = 1 THEN
            d := 4;
            RETRY;
          ELSEIF ERRNO = ERR_DIVZERO THEN
            d := 0;
            TRYNEXT;
          ENDIF
          TPWrite "main got" \\Num:=ERRNO;
          TRYNEXT;
        ENDPROC"""


def test_retry_trynext_raise_propagation(rapid):
    # s4c (S4C RAPID reference manual): an error in a routine without a handler goes to the caller's
    vc, res = rapid(_PROPAGATION, target="s4c")
    # 1st error (in Inv, no handler there) -> RETRY of the call with d = 4
    # "r := 1 / d" succeeds (d = 4) ... then Inner raises 55, re-raised to main, TRYNEXT
    assert res.tp_lines == ["r0.25", "skipped?", "inner55", "main got55", "end"]


def test_error_without_handler_stops_on_irc5(rapid):
    # irc5 (IRC5-era RAPID overview, error recovery): an error in a routine without an ERROR
    # handler calls the system error handler, which reports it and stops: main's handler never runs
    with pytest.raises(RapidRuntimeError, match=r"^t\.mod:6: ERR_DIVZERO: division by zero$"):
        rapid(_PROPAGATION)
    # the other reading as a setting: the same program propagates as on s4c
    prog = rapid.load(_PROPAGATION, error_without_handler="propagates")
    res = VirtualController(prog).run()
    assert res.tp_lines == ["r0.25", "skipped?", "inner55", "main got55", "end"]


def test_retry_limit(rapid):
    vc, res = rapid("""
        VAR num n := 0;
        VAR num got := 0;
        PROC Try()
          VAR num z := 0;
          z := 1 / z;
        ERROR
          n := n + 1;
          RETRY;
        ENDPROC
        PROC main()
          Try;
        ERROR
          IF ERRNO = ERR_EXCRTYMAX got := 1;
          TRYNEXT;
        ENDPROC""")
    assert vc.data("n") == 5.0      # 4 retries, the 5th error exceeds the limit
    assert vc.data("got") == 1.0


def test_error_number_list(rapid):
    with pytest.raises(RapidRuntimeError, match="ERR_OUTOFBND"):
        rapid("""
            VAR num a{2};
            PROC main()
              a{3} := 1;
            ERROR (ERR_DIVZERO)
              TRYNEXT;
            ENDPROC""")


def test_unhandled_error_propagates_with_line(rapid):
    with pytest.raises(RapidRuntimeError) as ei:
        rapid.__call__("""
            VAR num a{2};
            PROC Deep(num i)
              a{i} := 1;
            ENDPROC
            PROC main()
              Deep 3;
            ENDPROC""")
    assert str(ei.value) == "t.mod:5: ERR_OUTOFBND: array index 3 outside 1..2"


def test_exit_and_stop(rapid):
    _, res = rapid("""
        PROC main()
          TPWrite "a";
          EXIT;
          TPWrite "b";
        ENDPROC""")
    assert res.tp_lines == ["a"] and res.stop_reason == "exit"
    _, res = rapid("PROC main()\n  Stop;\n  TPWrite \"b\";\nENDPROC")
    assert res.tp_lines == [] and res.stop_reason == "stop"


def test_func_without_return(rapid):
    with pytest.raises(RapidRuntimeError, match="ERR_FNCNORET"):
        rapid("""
            VAR num x;
            FUNC num F()
              x := 1;
            ENDFUNC
            PROC main()
              x := F();
            ENDPROC""")


def test_incr_decr_add(rapid):
    vc, _ = rapid("""
        VAR num n := 1;
        VAR num a{2};
        PROC main()
          Incr n;
          Incr a{2};
          Add n, 10;
          Decr a{1};
        ENDPROC""")
    assert vc.data("n") == 12.0 and vc.data("a") == [-1.0, 1.0]


def test_busy_loop_is_reported(rapid):
    with pytest.raises(RapidRuntimeError, match="ERR_BUSYLOOP"):
        rapid("""
            VAR bool done;
            PROC main()
              WHILE NOT done DO
              ENDWHILE
            ENDPROC""", max_statements_without_wait=10000)


def test_case_insensitive(rapid):
    vc, _ = rapid("""
        var NUM Counter := 1;
        proc MAIN()
          counter := COUNTER + 1;
          if counter = 2 then
            tpwrite "two";
          endif
        endproc""")
    assert vc.data("COUNTER") == 2.0


def test_exitcycle_ends_the_run_as_a_completed_cycle_with_its_own_reason(rapid):
    """ExitCycle starts the next cycle on a controller; a run here is one cycle: it ends there,
    stop_reason "exitcycle", the data as the cycle left them, the UNDO of the routine left run."""
    vc, res = rapid("""
        VAR num n := 0;
        PROC Inner()
          n := 5;
          ExitCycle;
          n := 6;
        UNDO
          TPWrite "undo";
        ENDPROC
        PROC main()
          Inner;
          n := 7;
        ENDPROC
    """, undo_on_exit=False)
    assert res.stop_reason == "exitcycle"
    assert res.tp_lines == ["undo"] and res.undo_handlers_run == ["Inner"]
    assert vc.data("n") == 5
