"""Simulated clock, motions, timer interrupts, trap cost model, hooks."""
import pytest

from fswgen.reference.rapid import Hooks, RapidRuntimeError

COUNTER = """
    VAR intnum t1;
    VAR num cnt := 0;
    TRAP tick
      cnt := cnt + 1;
    ENDTRAP
"""


def test_itimer_during_waittime_fires_ten_times(rapid):
    vc, res = rapid(COUNTER + """
        PROC main()
          CONNECT t1 WITH tick;
          ITimer 0.1, t1;
          WaitTime 1.0;
          IDelete t1;
          WaitTime 1.0;
        ENDPROC""")
    assert vc.data("cnt") == 10.0
    assert res.traps_run == {"tick": 10}
    assert res.end_time_s == 2.0


def test_itimer_during_movel_fires_ten_times(rapid):
    times = []
    vc, res = rapid(COUNTER + """
        CONST robtarget p0 := [[0,0,0],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
        CONST robtarget p1 := [[100,0,0],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
        PROC main()
          MoveL p0, v100, fine, tool0;
          CONNECT t1 WITH tick;
          ITimer 0.1, t1;
          MoveL p1, v100, z10, tool0 \\WObj:=wobj0;
          IDelete t1;
        ENDPROC""", hooks=Hooks(on_trap_start=lambda n, t: times.append(t)))
    assert vc.data("cnt") == 10.0
    assert res.end_time_s == pytest.approx(1.0, abs=1e-6)
    # due times are exact multiples of the float32 period rounded to microseconds
    assert times == [k * 0.1 for k in range(1, 11)] or \
        all(abs(t - k * 0.1) < 1e-6 for t, k in zip(times, range(1, 11)))


def test_single_timer(rapid):
    vc, _ = rapid(COUNTER + """
        PROC main()
          CONNECT t1 WITH tick;
          ITimer \\Single, 0.25, t1;
          WaitTime 2;
        ENDPROC""")
    assert vc.data("cnt") == 1.0


def test_isleep_drops_iwatch_resumes(rapid):
    vc, _ = rapid(COUNTER + """
        PROC main()
          CONNECT t1 WITH tick;
          ITimer 0.1, t1;
          WaitTime 0.35;
          ISleep t1;
          WaitTime 0.5;
          IWatch t1;
          WaitTime 0.5;
          IDelete t1;
        ENDPROC""")
    # 0.1 0.2 0.3 fire; 0.4..0.8 dropped; 0.9 1.0 1.1 1.2 1.3 fire
    assert vc.data("cnt") == 8.0


def test_idisable_queues_fifo_and_delivers_after_ienable(rapid):
    vc, res = rapid("""
        VAR intnum ta;
        VAR intnum tb;
        VAR string order := "";
        TRAP trA
          order := order + "A";
        ENDTRAP
        TRAP trB
          order := order + "B";
        ENDTRAP
        PROC main()
          CONNECT ta WITH trA;
          CONNECT tb WITH trB;
          ITimer \\Single, 0.2, tb;
          ITimer \\Single, 0.1, ta;
          IDisable;
          WaitTime 0.5;
          order := order + "|";
          IEnable;
          order := order + "|";
        ENDPROC""")
    # queued in due order (A at 0.1, B at 0.2), delivered at IEnable, before the next statement
    assert vc.data("order") == "|AB|"
    assert res.traps_run == {"trA": 1, "trB": 1}


def test_trap_never_nests(rapid):
    vc, _ = rapid("""
        VAR intnum tslow;
        VAR intnum tfast;
        VAR string log := "";
        TRAP slow
          log := log + "s(";
          WaitTime 0.35;
          log := log + ")";
        ENDTRAP
        TRAP fast
          log := log + "f";
        ENDTRAP
        PROC main()
          CONNECT tslow WITH slow;
          CONNECT tfast WITH fast;
          ITimer \\Single, 0.1, tslow;
          ITimer 0.2, tfast;
          WaitTime 0.5;
          IDelete tfast;
        ENDPROC""")
    # slow runs 0.1..0.45; fast due at 0.2 and 0.4 is queued and runs after slow ends
    assert vc.data("log") == "s()ff"


def test_error_in_trap_stops_program(rapid):
    with pytest.raises(RapidRuntimeError) as ei:
        rapid("""
            VAR intnum t1;
            VAR num z := 0;
            VAR num handled := 0;
            TRAP bad
              z := 1 / z;
            ENDTRAP
            PROC main()
              CONNECT t1 WITH bad;
              ITimer 0.1, t1;
              WaitTime 1;
            ERROR
              handled := 1;
              TRYNEXT;
            ENDPROC""")
    assert str(ei.value) == "t.mod:7: ERR_DIVZERO: division by zero (in trap bad)"


def test_interrupt_without_trap_is_fatal(rapid):
    with pytest.raises(RapidRuntimeError, match="ERR_UNKINO"):
        rapid("""
            VAR intnum t1;
            PROC main()
              ITimer 0.1, t1;
              WaitTime 1;
            ENDPROC""")


def test_connect_twice_is_an_error(rapid):
    with pytest.raises(RapidRuntimeError, match="ERR_ALRDYCNT"):
        rapid(COUNTER + """
            PROC main()
              CONNECT t1 WITH tick;
              CONNECT t1 WITH tick;
            ENDPROC""")


def test_intno(rapid):
    vc, _ = rapid("""
        VAR intnum ta;
        VAR intnum tb;
        VAR num seen{2};
        TRAP tr
          IF INTNO = ta seen{1} := seen{1} + 1;
          IF INTNO = tb seen{2} := seen{2} + 1;
        ENDTRAP
        PROC main()
          CONNECT ta WITH tr;
          CONNECT tb WITH tr;
          ITimer 0.1, ta;
          ITimer 0.25, tb;
          WaitTime 1;
        ENDPROC""")
    assert vc.data("seen") == [10.0, 4.0]


def test_overrun_cost_model(rapid):
    src = COUNTER.replace("cnt := cnt + 1;", "cnt := cnt + 1;\n      TPWrite \"x\";") + """
        PROC main()
          CONNECT t1 WITH tick;
          ITimer 0.1, t1;
          WaitTime 1;
        ENDPROC"""
    # 2 statements + 1 I/O instruction per trap
    _, res = rapid(src, trap_statement_cost_s=0.01, trap_io_cost_s=0.05)
    assert res.overruns == 0
    assert res.max_trap_duration_s["tick"] == pytest.approx(0.07)
    _, res = rapid(src, trap_statement_cost_s=0.01, trap_io_cost_s=0.09)
    assert res.overruns == 10
    assert res.end_time_s == 1.0          # the cost model never moves the clock


def test_max_time_stops_run(rapid):
    vc, res = rapid(COUNTER + """
        PROC main()
          CONNECT t1 WITH tick;
          ITimer 0.1, t1;
          WHILE TRUE DO
            WaitTime 1;
          ENDWHILE
        ENDPROC""", max_time_s=2.5)
    assert res.stop_reason == "max_time" and res.end_time_s == 2.5
    assert vc.data("cnt") == 25.0


def test_hooks_analog_input_output_corr_trap(rapid):
    calls = []
    hooks = Hooks(
        analog_input=lambda name, t: calls.append(("ai", name, t)) or 2.5 * t,
        output=lambda name, v, t: calls.append(("ao", name, v, t)),
        corr_write=lambda x, y, z, t: calls.append(("corr", x, y, z, t)),
        on_trap=lambda name, t: calls.append(("trap", name, t)))
    vc, res = rapid("""
        VAR intnum t1;
        VAR corrdescr cd;
        VAR num f;
        VAR pos off;
        TRAP ctl
          f := AInput(AI_Force);
          off.z := f;
          CorrWrite cd, off;
          SetAO ao_cmd, f * 2;
        ENDTRAP
        PROC main()
          CorrCon cd;
          CONNECT t1 WITH ctl;
          ITimer \\Single, 0.5, t1;
          WaitTime 1;
          CorrDiscon cd;
        ENDPROC""", signals={"ai_force": "ai", "ao_cmd": "ao"}, hooks=hooks)
    assert calls == [("trap", "ctl", 0.5), ("ai", "ai_force", 0.5),
                     ("corr", 0.0, 0.0, 1.25, 0.5), ("ao", "ao_cmd", 2.5, 0.5),
                     ("trap", "ctl", 0.5)]


def test_undeclared_signal_is_a_load_error(rapid):
    from fswgen.reference.rapid import RapidSemanticError
    with pytest.raises(RapidSemanticError) as ei:
        rapid("VAR num f;\nPROC main()\n  f := AInput(ai_x);\nENDPROC", signals={"ai_y": "ai"})
    assert str(ei.value) == "t.mod:4:15: semantic error: undeclared signal 'ai_x'"


def test_corr_moves_tcp_on_corr_path(rapid):
    seen = []

    class Plant:
        vc = None

    def ai(name, t):
        seen.append((t, Plant.vc.tcp()))
        return 0.0
    src = """
        CONST robtarget p0 := [[0,0,0],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
        CONST robtarget p1 := [[100,0,0],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
        VAR intnum t1;
        VAR corrdescr cd;
        VAR num f;
        VAR pos off := [0, 0, -2];
        TRAP ctl
          f := AInput(ai_f);
          CorrWrite cd, off;
        ENDTRAP
        PROC main()
          MoveL p0, v100, fine, tool0;
          CorrCon cd;
          CONNECT t1 WITH ctl;
          ITimer 0.5, t1;
          MoveL p1, v100, fine, tool0 \\Corr;
        ENDPROC"""
    from fswgen.reference.rapid import VirtualController
    prog = rapid.load(src)
    vc = VirtualController(prog, signals={"ai_f": "ai"}, hooks=Hooks(analog_input=ai))
    Plant.vc = vc
    vc.run()
    # at 0.5 s (before the first CorrWrite) the TCP is at x=50 without offset; at 1.0 s at
    # the end of the path with the absolute offset z = -2 written at 0.5 s
    assert seen[0][0] == 0.5 and seen[0][1] == pytest.approx([50.0, 0.0, 0.0])
    assert seen[1][0] == 1.0 and seen[1][1] == pytest.approx([100.0, 0.0, -2.0])


def test_clock(rapid):
    vc, _ = rapid("""
        VAR clock c;
        VAR num t1;
        VAR num t2;
        PROC main()
          ClkReset c;
          ClkStart c;
          WaitTime 1.5;
          t1 := ClkRead(c);
          ClkStop c;
          WaitTime 1;
          t2 := ClkRead(c);
        ENDPROC""")
    assert vc.data("t1") == 1.5 and vc.data("t2") == 1.5


def test_moveabsj_and_wobj(rapid):
    vc, res = rapid("""
        CONST jointtarget j := [[0,0,0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
        VAR wobjdata w := [FALSE, TRUE, "", [[100,0,0],[1,0,0,0]], [[0,0,0],[1,0,0,0]]];
        CONST robtarget p1 := [[0,0,0],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
        PROC main()
          MoveAbsJ j, v100, fine, tool0;
          MoveL p1, v50, fine, tool0 \\WObj:=w;
        ENDPROC""", moveabsj_time_s=0.5)
    # the work object shifts the target to world x = 100: 100 mm at 50 mm/s = 2 s
    assert res.end_time_s == pytest.approx(2.5)
