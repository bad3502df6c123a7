"""UNDO handlers and the stop from outside (stop_at_s).

ABB's RAPID overview: a routine can be aborted at any point by moving the program pointer out
of it; its UNDO handler is then executed automatically, for clean-up such as closing a file.
The interpreter runs the handlers of every routine still active, innermost first (a trap on top
of the routine it interrupted), and never for a routine that returned normally.
"""
import pytest

from fswgen.reference.rapid import Hooks, RapidSemanticError, VirtualController, load_program
from fswgen.reference.rapid.compiler import MAX_LOCAL_VALUES  # noqa: F401  (bounds stay importable)
from fswgen.reference.rapid.parser import MAX_STATEMENT_NESTING

P = "[[{x},0,0],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]]"

CELL = f"""
    VAR intnum tick;
    VAR iodev log;
    VAR corrdescr cd;
    VAR num n := 0;
    PROC main()
      Open "HOME:" \\File:="log.txt", log \\Write;
      CONNECT tick WITH sample;
      ITimer 0.1, tick;
      CorrCon cd;
      weld;
      TPWrite "after weld";
      IDelete tick;
      CorrDiscon cd;
      Close log;
    UNDO
      TPWrite "undo main";
      Close log;
    ENDPROC
    PROC weld()
      VAR num x := 7;
      MoveL {P.format(x=0)}, v100, fine, tool0;
      MoveL {P.format(x=100)}, [10,500,5000,1000], fine, tool0;
    UNDO
      TPWrite "undo weld ", \\Num:=x;
      IDelete tick;
      CorrDiscon cd;
    ENDPROC
    TRAP sample
      n := n + 1;
      Write log, "n " + NumToStr(n, 0);
    ENDTRAP
"""


def test_stop_mid_motion_runs_undo_innermost_first(rapid):
    vc, res = rapid(CELL, stop_at_s=2.55)
    assert res.stop_reason == "outside" and res.stopped_from_outside
    # weld is the innermost active routine; its local x is still in scope in its handler
    assert res.tp_lines == ["undo weld 7", "undo main"]
    assert res.undo_handlers_run == ["weld", "main"]
    assert res.end_time_s == pytest.approx(2.55)
    assert vc.tcp() == pytest.approx([25.5, 0.0, 0.0])   # 10 mm/s for 2.55 s: stopped where it was
    assert vc.data("n") == 25.0                          # samples at 0.1 ... 2.5 s
    assert res.live_interrupts == [] and res.connected_corrections == [] and res.open_files == []
    assert res.files["log.txt"].splitlines()[-1] == "n 25"


def test_without_a_stop_no_undo_runs_and_leftovers_are_reported(rapid):
    vc, res = rapid(CELL.replace("      IDelete tick;\n      CorrDiscon cd;\n      Close log;\n    UNDO", "    UNDO"))
    assert res.stop_reason == "end" and not res.stopped_from_outside
    assert res.tp_lines == ["after weld"] and res.undo_handlers_run == []
    assert res.live_interrupts == [{"intno": 1, "trap": "sample", "period_s": pytest.approx(0.1),
                                    "single": False, "asleep": False}]
    assert res.connected_corrections == [[0.0, 0.0, 0.0]]
    assert res.open_files == ["log.txt"]


def test_stop_without_undo_handlers_leaves_everything_connected(rapid):
    src = CELL.replace("    UNDO\n      TPWrite \"undo main\";\n      Close log;\n", "")
    src = src.replace("    UNDO\n      TPWrite \"undo weld \", \\Num:=x;\n      IDelete tick;\n"
                      "      CorrDiscon cd;\n", "")
    vc, res = rapid(src, stop_at_s=1.0)
    assert res.stopped_from_outside and res.tp_lines == []
    assert [i["trap"] for i in res.live_interrupts] == ["sample"]
    assert len(res.connected_corrections) == 1 and res.open_files == ["log.txt"]
    assert "log.txt" in res.files      # the interpreter still closes it and returns its text


def test_routines_that_returned_do_not_undo(rapid):
    vc, res = rapid("""
        PROC main()
          first;
          WaitTime 5;
        UNDO
          TPWrite "undo main";
        ENDPROC
        PROC first()
          WaitTime 1;
        UNDO
          TPWrite "undo first";
        ENDPROC""", stop_at_s=3.0)
    assert res.tp_lines == ["undo main"] and res.end_time_s == 3.0


def test_stop_inside_a_trap_undoes_the_trap_first(rapid):
    """A trap that waits is on top of the routine it interrupted."""
    vc, res = rapid("""
        VAR intnum i1;
        PROC main()
          CONNECT i1 WITH slow;
          ITimer \\Single, 0.5, i1;
          WaitTime 10;
        UNDO
          TPWrite "undo main";
          IDelete i1;
        ENDPROC
        TRAP slow
          TPWrite "trap";
          WaitTime 2;
          TPWrite "trap done";
        UNDO
          TPWrite "undo slow";
        ENDTRAP""", stop_at_s=1.0)
    assert res.tp_lines == ["trap", "undo slow", "undo main"]
    assert res.traps_run == {} and res.live_interrupts == []


def test_no_interrupt_after_the_stop_even_when_undo_waits(rapid):
    vc, res = rapid("""
        VAR intnum i1;
        VAR num n := 0;
        PROC main()
          CONNECT i1 WITH tick;
          ITimer 0.1, i1;
          WaitTime 10;
        UNDO
          WaitTime 1;
          TPWrite "undo at ", \\Num:=n;
        ENDPROC
        TRAP tick
          n := n + 1;
        ENDTRAP""", stop_at_s=0.55)
    assert res.tp_lines == ["undo at 5"]
    assert res.end_time_s == pytest.approx(1.55)        # the handler's own wait still takes time
    assert [i["trap"] for i in res.live_interrupts] == ["tick"]   # the handler did not delete it


@pytest.mark.parametrize("undo_on_exit,lines", [(True, ["undo sub", "undo main"]), (False, [])])
def test_exit_aborts_the_active_routines(rapid, undo_on_exit, lines):
    vc, res = rapid("""
        PROC main()
          sub;
        UNDO
          TPWrite "undo main";
        ENDPROC
        PROC sub()
          EXIT;
        UNDO
          TPWrite "undo sub";
        ENDPROC""", undo_on_exit=undo_on_exit)
    assert res.stop_reason == "exit" and res.tp_lines == lines and not res.stopped_from_outside


def test_stop_instruction_and_normal_end_do_not_undo(rapid):
    for body in ("Stop;", "WaitTime 1;"):
        vc, res = rapid(f"""
            PROC main()
              {body}
            UNDO
              TPWrite "undo";
            ENDPROC""")
        assert res.tp_lines == []


def test_return_ends_the_handler_and_error_handler_is_separate(rapid):
    vc, res = rapid("""
        VAR num k := 0;
        PROC main()
          k := 1 / k;
          WaitTime 5;
        ERROR
          TPWrite "error";
          TRYNEXT;
        UNDO
          TPWrite "undo 1";
          IF k = 0 RETURN;
          TPWrite "undo 2";
        ENDPROC""", stop_at_s=1)
    assert res.tp_lines == ["error", "undo 1"]


def test_error_in_undo_is_not_handled_by_the_error_handler(rapid):
    from fswgen.reference.rapid import RapidRuntimeError
    with pytest.raises(RapidRuntimeError, match="ERR_DIVZERO"):
        rapid("""
            VAR num k := 0;
            PROC main()
              WaitTime 5;
            ERROR
              TPWrite "error";
              TRYNEXT;
            UNDO
              k := 1 / k;
            ENDPROC""", stop_at_s=1)


@pytest.mark.parametrize("stmt", ["RETRY;", "TRYNEXT;", "RAISE;", "RETURN 1;"])
def test_handler_only_statements_refused_in_undo(rapid, stmt):
    with pytest.raises(RapidSemanticError):
        rapid.load(f"""
            FUNC num f()
              RETURN 2;
            UNDO
              {stmt}
            ENDFUNC
            PROC main()
            ENDPROC""")


def test_undo_assigns_routine_locals_and_globals(rapid):
    vc, res = rapid("""
        VAR num g := 0;
        PROC main()
          VAR num loc := 3;
          loc := loc + 1;
          WaitTime 5;
        UNDO
          loc := loc * 10;
          g := loc;
        ENDPROC""", stop_at_s=1)
    assert vc.data("g") == 40.0


def test_undo_in_a_function_called_during_a_motion(rapid):
    """A FUNC active when the stop comes (it waits) is aborted like a PROC."""
    vc, res = rapid("""
        FUNC num slow()
          WaitTime 3;
          RETURN 1;
        UNDO
          TPWrite "undo slow";
        ENDFUNC
        PROC main()
          VAR num v;
          v := slow();
        UNDO
          TPWrite "undo main";
        ENDPROC""", stop_at_s=1)
    assert res.tp_lines == ["undo slow", "undo main"]


def test_stop_after_the_program_ended_changes_nothing(rapid):
    vc, res = rapid(CELL, stop_at_s=100)
    assert res.stop_reason == "end" and res.tp_lines == ["after weld"]


def test_stop_beyond_the_time_limit_is_the_time_limit(rapid):
    vc, res = rapid(CELL, stop_at_s=100, max_time_s=2)
    assert res.stop_reason == "max_time" and res.tp_lines == [] and not res.stopped_from_outside


def test_stop_at_must_be_a_time():
    prog = load_program("MODULE M\n PROC main()\n ENDPROC\nENDMODULE\n", "m.mod")
    for bad in (-1, float("nan")):
        with pytest.raises(ValueError):
            VirtualController(prog, stop_at_s=bad)


def test_on_trap_hooks_see_the_stopped_trap_start_only(rapid):
    seen = []
    rapid("""
        VAR intnum i1;
        PROC main()
          CONNECT i1 WITH slow;
          ITimer \\Single, 0.5, i1;
          WaitTime 10;
        ENDPROC
        TRAP slow
          WaitTime 2;
        ENDTRAP""", stop_at_s=1.0,
          hooks=Hooks(on_trap_start=lambda n, t: seen.append(("start", n)),
                      on_trap_end=lambda n, t: seen.append(("end", n))))
    assert seen == [("start", "slow")]


def test_deepest_nesting_with_error_and_undo_handlers_compiles(rapid):
    """The UNDO try block adds one Python block: MAX_STATEMENT_NESTING loops still compile."""
    loops = "WHILE x < 2 DO\n" * MAX_STATEMENT_NESTING + "x := x + 1;\n" + "ENDWHILE\n" * MAX_STATEMENT_NESTING
    vc, res = rapid(f"""
        VAR num x := 1;
        PROC main()
          {loops}
          WaitTime 5;
        ERROR
          TRYNEXT;
        UNDO
          {loops}
        ENDPROC""", stop_at_s=1)
    assert vc.data("x") == 2.0


def test_on_call_and_on_return_bracket_each_routine(rapid):
    """The cell switches its plant per weld routine: every PROC/FUNC entry and exit, in order,
    with the simulated time; a routine left by the stop is left after its UNDO handler."""
    seen = []
    vc, res = rapid("""
        FUNC num two()
          RETURN 2;
        ENDFUNC
        PROC main()
          weld_a;
          weld_b;
        ENDPROC
        PROC weld_a()
          WaitTime two();
        ENDPROC
        PROC weld_b()
          WaitTime 3;
        UNDO
          TPWrite "undo b";
        ENDPROC""", stop_at_s=4,
        hooks=Hooks(on_call=lambda n, t: seen.append(("call", n, t)),
                    on_return=lambda n, t: seen.append(("return", n, t)),
                    tpwrite=lambda s: seen.append(("tp", s))))
    assert seen == [("call", "main", 0.0), ("call", "weld_a", 0.0), ("call", "two", 0.0),
                    ("return", "two", 0.0), ("return", "weld_a", 2.0), ("call", "weld_b", 2.0),
                    ("tp", "undo b"), ("return", "weld_b", 4.0), ("return", "main", 4.0)]


def test_call_routines_limits_the_hooks_to_the_routines_named(rapid):
    seen = []
    rapid("""
        PROC main()
          a;
          b;
        ENDPROC
        PROC a()
        ENDPROC
        PROC b()
          a;
        ENDPROC""", hooks=Hooks(on_call=lambda n, t: seen.append(n), call_routines=frozenset({"A", "main"})))
    assert seen == ["main", "a", "a"]
