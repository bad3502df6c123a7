"""A cell in one task: a system module with the cell's tool and work object, two weld modules
whose module-level names are all LOCAL, and a user's main that calls their entry routines in
turn. The hooks on_call / on_return switch the simulated plant per weld routine; a stop from
outside during the second weld runs its UNDO handler, which must leave nothing behind.

The weld modules are hand-written in the shape the generated ones take (an entry
routine with an UNDO handler that deletes the interrupt, disconnects the correction and closes
the log); the expected values are set by the hand-written plants (a constant force per weld).
"""
import pytest

from fswgen.reference.rapid import Hooks, VirtualController, load_program

CELL_SYS = """MODULE FswCell(SYSMODULE)
  PERS tooldata tFsw := [TRUE, [[0, 0, 100], [1, 0, 0, 0]], [1, [0, 0, 1], [1, 0, 0, 0], 0, 0, 0]];
  PERS wobjdata wPlate := [FALSE, TRUE, "", [[0, 0, 0], [1, 0, 0, 0]], [[0, 0, 0], [1, 0, 0, 0]]];
ENDMODULE
"""


def weld_module(name: str, length_mm: int) -> str:
    """A weld: sample the force every 0.1 s into the weld's own log during a traverse at 10 mm/s."""
    return f"""MODULE {name}
  LOCAL VAR intnum iSample;
  LOCAL VAR iodev log;
  LOCAL VAR corrdescr corr;
  LOCAL VAR num k := 0;
  LOCAL CONST robtarget pStart := [[0,0,0],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
  LOCAL CONST robtarget pEnd := [[{length_mm},0,0],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
  LOCAL TRAP Sample
    k := k + 1;
    Write log, NumToStr(k, 0) + "," + NumToStr(AInput(aiForce), 2);
    CorrWrite corr, [0, 0, -0.01 * k];
  ENDTRAP
  PROC FswWeld_{name}()
    k := 0;
    Open "HOME:" \\File:="{name}.csv", log \\Write;
    MoveL pStart, v100, fine, tFsw \\WObj:=wPlate;
    CorrCon corr;
    CONNECT iSample WITH Sample;
    ITimer 0.1, iSample;
    MoveL pEnd, [10, 500, 5000, 1000], fine, tFsw \\WObj:=wPlate \\Corr;
    IDelete iSample;
    CorrDiscon corr;
    Close log;
  UNDO
    IDelete iSample;
    CorrDiscon corr;
    Close log;
  ENDPROC
ENDMODULE
"""


USER_MAIN = """MODULE CellMain
  PROC main()
    FswWeld_WeldA;
    TPWrite "A done";
    FswWeld_WeldB;
    TPWrite "B done";
  ENDPROC
ENDMODULE
"""

FORCE_kN = {"FswWeld_WeldA": 4.25, "FswWeld_WeldB": 7.5}


def run_cell(**settings):
    prog = load_program([(USER_MAIN, "CellMain.mod"), (weld_module("WeldA", 10), "WeldA.mod"),
                         (weld_module("WeldB", 20), "WeldB.mod"), (CELL_SYS, "FswCell.sys")])
    active, calls = [], []

    def on_call(name, t):
        calls.append(("call", name, t))
        if name in FORCE_kN:
            active.append(name)

    def on_return(name, t):
        calls.append(("return", name, t))
        if name in FORCE_kN:
            active.pop()

    hooks = Hooks(on_call=on_call, on_return=on_return,
                  analog_input=lambda sig, t: FORCE_kN[active[-1]] if active else 0.0)
    vc = VirtualController(prog, signals={"aiForce": "ai"}, hooks=hooks, **settings)
    return vc, vc.run(), calls


def test_main_calls_two_weld_modules_each_with_its_own_plant_and_log():
    vc, res, calls = run_cell()
    assert res.stop_reason == "end" and res.tp_lines == ["A done", "B done"]
    a, b = res.files["WeldA.csv"].splitlines(), res.files["WeldB.csv"].splitlines()
    assert len(a) == 10 and len(b) == 20        # 10 mm and 20 mm at 10 mm/s, a sample every 0.1 s
    assert all(line.endswith(",4.25") for line in a) and all(line.endswith(",7.50") for line in b)
    assert (a[-1], b[-1]) == ("10,4.25", "20,7.50")   # each module counts with its own LOCAL k
    assert [c[:2] for c in calls] == [("call", "main"), ("call", "FswWeld_WeldA"), ("return", "FswWeld_WeldA"),
                                      ("call", "FswWeld_WeldB"), ("return", "FswWeld_WeldB"), ("return", "main")]
    # A: 10 mm at 10 mm/s; B: back to x = 0 (10 mm at 100 mm/s), then 20 mm at 10 mm/s
    assert [c[2] for c in calls[1:5]] == pytest.approx([0.0, 1.0, 1.0, 3.1])
    assert res.live_interrupts == [] and res.connected_corrections == [] and res.open_files == []
    assert vc.data("k", module="WeldA") == 10.0 and vc.data("k", module="WeldB") == 20.0


def test_stop_during_the_second_weld_leaves_nothing_behind():
    vc, res, calls = run_cell(stop_at_s=2.15)   # B's traverse and its timer start at 1.1 s
    assert res.stopped_from_outside and res.tp_lines == ["A done"]
    assert res.undo_handlers_run == ["FswWeld_WeldB"]
    assert res.live_interrupts == [] and res.connected_corrections == [] and res.open_files == []
    assert res.files["WeldA.csv"].count("\n") == 10
    assert res.files["WeldB.csv"].splitlines()[-1] == "10,7.50"    # samples at 1.2 ... 2.1 s
    assert calls[-2:] == [("return", "FswWeld_WeldB", 2.15), ("return", "main", 2.15)]
    # stopped mid-traverse: 1.05 s at 10 mm/s; the UNDO handler disconnected the correction
    assert vc.tcp() == pytest.approx([10.5, 0.0, 0.0])


def test_stop_without_undo_would_leave_the_weld_connected():
    """The same stop in a weld module without its UNDO handler: what the verify stage catches."""
    bare = weld_module("WeldB", 20).replace("  UNDO\n    IDelete iSample;\n    CorrDiscon corr;\n    Close log;\n", "")
    prog = load_program([(USER_MAIN, "CellMain.mod"), (weld_module("WeldA", 10), "WeldA.mod"),
                         (bare, "WeldB.mod"), (CELL_SYS, "FswCell.sys")])
    res = VirtualController(prog, signals={"aiForce": "ai"}, stop_at_s=2.15).run()
    assert [i["trap"] for i in res.live_interrupts] == ["Sample"]
    assert res.connected_corrections == [pytest.approx([0.0, 0.0, -0.1])]   # 10 samples of -0.01 mm
    assert res.open_files == ["WeldB.csv"]
