"""VelSet, AccSet, ConfL, ConfJ, SingArea and TPErase are modelled, never a silent no-op (DESIGN.md,
"Motion settings"): VelSet changes the time of the motions that follow; every setting is in the
run's result with its file and line, for a check (fswgen verify) to see."""
from __future__ import annotations

import pytest

from fswgen.reference.rapid import RapidRuntimeError, RapidSyntaxError, registry

EXT = "[9E9,9E9,9E9,9E9,9E9,9E9]"


def to(x):
    return f"[[{x},0,0],[1,0,0,0],[0,0,0,0],{EXT}]"


def moves_of(rapid, body):
    moves = []
    from fswgen.reference.rapid import Hooks

    vc, res = rapid(f"PROC main()\n{body}\nENDPROC", hooks=Hooks(on_move=moves.append))
    return res, [round(m["t_end_s"] - m["t_start_s"], 6) for m in moves], moves


def test_velset_override_scales_and_max_limits_the_tcp_speed(rapid):
    res, times, moves = moves_of(rapid, f"""
      MoveL {to(100)}, v100, fine, tool0;
      VelSet 50, 800;
      MoveL {to(200)}, v100, fine, tool0;
      VelSet 100, 10;
      MoveL {to(300)}, v100, fine, tool0 \\V:=50;
      VelSet 200, 5000;
      MoveL {to(400)}, v100, fine, tool0;""")
    # 100 mm at 100, at 50 % of 100, at 50 capped to 10, at 200 % of 100 mm/s
    assert times == [1.0, 2.0, 10.0, 0.5]
    assert [m["v_mm_s"] for m in moves] == [100.0, 50.0, 10.0, 200.0]
    assert [m["v_programmed_mm_s"] for m in moves] == [100.0, 100.0, 50.0, 100.0]
    assert res.end_time_s == 13.5


def test_velset_lengthens_a_timed_motion_and_max_does_not_limit_it(rapid):
    res, times, _ = moves_of(rapid, f"""
      VelSet 50, 1;
      MoveL {to(100)}, v100, fine, tool0 \\T:=2;
      MoveAbsJ [[0,0,0,0,0,0],{EXT}], v100, fine, tool0 \\T:=1;""")
    assert times == [4.0, 2.0]


def test_without_velset_every_speed_is_as_programmed(rapid):
    res, times, moves = moves_of(rapid, f"MoveL {to(100)}, vmax, fine, tool0;")
    assert moves[0]["v_mm_s"] == 7000.0 and moves[0]["override_pct"] == 100.0
    assert res.motion_settings == []


def test_every_setting_is_recorded_with_its_line(rapid):
    _, res = rapid("""
        PROC main()
          VelSet 100, 1;
          AccSet 100, 100;
          ConfL \\Off;
          ConfJ \\On;
          SingArea \\Wrist;
          TPErase;
        ENDPROC""")
    rec = [(s["instruction"], s["line"]) for s in res.motion_settings]
    assert rec == [("VelSet", 4), ("AccSet", 5), ("ConfL", 6), ("ConfJ", 7), ("SingArea", 8)]
    assert res.motion_settings[0]["max_mm_s"] == 1.0 and res.motion_settings[2]["mode"] == "Off"
    assert {s["file"] for s in res.motion_settings} == {"t.mod"}
    assert res.tp_erases_s == [0.0]


@pytest.mark.parametrize("stmt", ["VelSet 0, 100;", "VelSet 100, -1;", "AccSet 0, 100;"])
def test_a_setting_out_of_range_is_an_argument_error(rapid, stmt):
    with pytest.raises(RapidRuntimeError, match="ERR_ARGVALERR"):
        rapid(f"PROC main()\n  {stmt}\nENDPROC")


@pytest.mark.parametrize("stmt", ["ConfL;", "SingArea;"])
def test_a_configuration_setting_needs_its_switch(rapid, stmt):
    with pytest.raises(RapidSyntaxError, match="needs one of"):
        rapid(f"PROC main()\n  {stmt}\nENDPROC")


@pytest.mark.parametrize("name", ["VelSet", "AccSet", "ConfL", "ConfJ", "SingArea", "TPErase"])
def test_no_declared_instruction_compiles_to_nothing(rapid, name):
    """Each of these once compiled to `pass`: its code now calls the controller."""
    args = {"VelSet": " 100, 1", "AccSet": " 100, 100", "ConfL": " \\Off", "ConfJ": " \\On",
            "SingArea": " \\Wrist", "TPErase": ""}[name]
    prog = rapid.load(f"PROC main()\n  {name}{args};\nENDPROC")
    assert f"_b_{name.lower()}(" in prog.source
    assert registry.declared("instruction")[name.lower()].code is not None


@pytest.mark.parametrize("stmt", [f"MoveL {to(1)}, v100, fine, tool0 \\Conc;",
                                  f"MoveJ {to(1)}, v100, z10, tool0 \\Conc;",
                                  f"MoveAbsJ [[0,0,0,0,0,0],{EXT}] \\NoEOffs, v100, fine, tool0 \\Conc;"])
def test_conc_is_refused_by_name(rapid, stmt):
    with pytest.raises(RapidSyntaxError, match=r"unsupported: not supported by this interpreter: Move\w+ \\Conc"):
        rapid(f"PROC main()\n  {stmt}\nENDPROC")
