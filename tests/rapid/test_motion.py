"""StopMove / StartMove / ClearPath during a long MoveL, under both ClearPath readings.

ABB: StopMove stops the robot's movement (the program goes on; in a trap the interrupted motion
instruction does not advance) until StartMove. What ClearPath does to the interrupted motion
instruction is not verified here: clearpath_mode "ends_motion" (the MoveL ends where the robot
stands, the program goes on after it) or "resumes" (the MoveL goes on toward its target after
StartMove). The expected traces are the hand-written piecewise-linear paths below.
"""
import pytest

from reference.rapid import Hooks, VirtualController

P = "[[{x},0,{z}],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]]"


def program(stop_trap: str, start_trap: str) -> str:
    return f"""
        VAR intnum isample;
        VAR intnum istop;
        VAR intnum istart;
        PROC main()
          MoveL {P.format(x=0, z=0)}, v100, fine, tool0;
          CONNECT isample WITH sample;
          ITimer 0.1, isample;
          CONNECT istop WITH stopper;
          ITimer \\Single, 2.0, istop;
          CONNECT istart WITH starter;
          ITimer \\Single, 3.0, istart;
          MoveL {P.format(x=1000, z=0)}, v100, fine, tool0;
          TPWrite "after traverse ", \\Pos:=CPos();
          MoveL Offs(CRobT(), 0, 0, 50), v100, fine, tool0;
          IDelete isample;
        ENDPROC
        TRAP sample
        ENDTRAP
        TRAP stopper
          {stop_trap}
        ENDTRAP
        TRAP starter
          {start_trap}
        ENDTRAP"""


def run(rapid, src, **kw):
    """Run with the TCP sampled at every 0.1 s sample trap (the hook reads the controller)."""
    trace = []
    hooks = Hooks(on_trap_start=lambda n, t: trace.append((round(t, 6), vc.tcp())) if n == "sample" else None)
    vc = VirtualController(rapid.load(src), hooks=hooks, **kw)
    return vc, vc.run(), trace


def expected_x(t: float, resumes: bool) -> float:
    """100 mm/s from x=0; standing 2 s..3 s; then on to 1000 mm (resumes) or ended at 200 mm."""
    if t <= 2.0:
        return 100.0 * t
    if t <= 3.0 or not resumes:
        return 200.0
    return min(1000.0, 200.0 + 100.0 * (t - 3.0))


@pytest.mark.parametrize("mode", ["ends_motion", "resumes"])
def test_stopmove_clearpath_startmove_trace(rapid, mode):
    vc, res, trace = run(rapid, program("StopMove;", "ClearPath;\n StartMove;"), clearpath_mode=mode)
    resumes = mode == "resumes"
    end_traverse = 11.0 if resumes else 3.0
    assert res.tp_lines == [f"after traverse [{1000 if resumes else 200},0,0]"]
    assert res.end_time_s == pytest.approx(end_traverse + 0.5)   # 50 mm up at 100 mm/s
    assert vc.tcp() == pytest.approx([1000.0 if resumes else 200.0, 0.0, 50.0])
    on_traverse = [(t, p) for t, p in trace if t <= end_traverse]
    assert len(on_traverse) >= 25
    for t, (x, y, z) in on_traverse:
        assert x == pytest.approx(expected_x(t, resumes), abs=1e-6), t
        assert (y, z) == (0.0, 0.0)
    for t, (x, y, z) in trace:
        if t > end_traverse:   # the retract: straight up from where the traverse ended
            assert x == pytest.approx(1000.0 if resumes else 200.0)
            assert z == pytest.approx(100.0 * (t - end_traverse), abs=1e-6)


def test_stopmove_startmove_without_clearpath_delays_the_motion(rapid):
    for mode in ("ends_motion", "resumes"):
        vc, res, trace = run(rapid, program("StopMove;", "StartMove;"), clearpath_mode=mode)
        assert res.tp_lines == ["after traverse [1000,0,0]"]
        assert res.end_time_s == pytest.approx(11.5)
        for t, (x, _, _) in trace:
            if t <= 11.0:
                assert x == pytest.approx(expected_x(t, True), abs=1e-6), t


def test_stopmove_without_startmove_stands_until_the_time_limit(rapid):
    vc, res, trace = run(rapid, program("StopMove;", ""), max_time_s=6)
    assert res.stop_reason == "max_time" and res.tp_lines == []
    assert vc.tcp() == pytest.approx([200.0, 0.0, 0.0])
    assert all(x == pytest.approx(200.0) for t, (x, _, _) in trace if t >= 2.0)
    assert res.end_time_s == 6.0                   # the clock ran while the robot stood


def test_stopmove_at_rest_holds_the_next_motion(rapid):
    vc, res = rapid(f"""
        VAR intnum istart;
        PROC main()
          CONNECT istart WITH starter;
          ITimer \\Single, 1.5, istart;
          StopMove;
          MoveL {P.format(x=100, z=0)}, v100, fine, tool0;
        ENDPROC
        TRAP starter
          TPWrite "start at ", \\Pos:=CPos();
          StartMove;
        ENDTRAP""")
    assert res.tp_lines == ["start at [0,0,0]"]
    assert res.end_time_s == pytest.approx(2.5)


def test_clearpath_in_a_trap_that_waits(rapid):
    """The guard's form: StopMove; ClearPath; StartMove in one trap, the trap also waiting."""
    for mode, x_end, t_end in (("ends_motion", 200.0, 3.0), ("resumes", 1000.0, 11.0)):
        vc, res, _ = run(rapid, program("StopMove;\n WaitTime 1;\n ClearPath;\n StartMove;", ""),
                         clearpath_mode=mode)
        assert res.tp_lines == [f"after traverse [{x_end:g},0,0]"], mode
        assert res.end_time_s == pytest.approx(t_end + 0.5), mode


def test_stop_from_outside_while_stopped(rapid):
    vc, res, _ = run(rapid, program("StopMove;", ""), stop_at_s=2.5)
    assert res.stopped_from_outside and vc.tcp() == pytest.approx([200.0, 0.0, 0.0])


def test_clearpath_mode_is_checked():
    from reference.rapid import VirtualController, load_program
    prog = load_program("MODULE M\n PROC main()\n ENDPROC\nENDMODULE\n", "m.mod")
    with pytest.raises(ValueError):
        VirtualController(prog, clearpath_mode="sometimes")
