"""fswgen generate: module contents, determinism, targets, refusals, --check and atomic writes."""

import copy
import difflib
import re
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from checkout import RAPID_OUT, REPO_ROOT
from fswgen import __version__, config
from fswgen.cli import main
from fswgen.job import JOBS_DIR, JobError, load_job, validate
from fswgen.render import LOG_DECIMALS, log_pieces, render, steptest_depths_f32
from fswgen.reference.controller import LOG_COLUMNS
from fswgen.reference.paper import TABLE1

RAW = {stem: tomllib.loads((JOBS_DIR / f"{stem}.toml").read_text())
       for stem in ("fig7_constant", "fig8_steps", "fig9_sine", "steptest_run1")}


def job_from(stem, mutate=None, name=None):
    raw = copy.deepcopy(RAW[stem])
    if mutate:
        mutate(raw)
    return validate(raw, JOBS_DIR / f"{name or stem}.toml")


def consts_of(text):
    return dict(re.findall(r"^  CONST num (\w+) := (-?[\d.]+);", text, re.M))


def strings_of(text):
    """String literal bodies outside comments."""
    out = []
    for line in text.splitlines():
        for m in re.finditer(r'"((?:[^"]|"")*)"|!.*', line):
            if m.group().startswith("!"):
                break
            out.append(m.group(1))
    return out


# ----------------------------------------------------------------- contents
@pytest.mark.parametrize("stem", ["fig7_constant", "fig8_steps", "fig9_sine"])
def test_every_controller_constant_reads_back_as_its_float32(stem):
    job = load_job(stem)
    text = render(job)
    consts = consts_of(text)
    params = config.controller_params(job)
    expected = params.constants()
    assert len(expected) == 27  # 24 controller constants + 3 guard thresholds
    inward = {"D_MIN": 1, "D_MAX": -1, "DD_MAX": -1}  # limits: the float32 on the safe side
    for name, value in expected.items():
        assert name in consts, name
        lit = np.float32(consts[name])
        if name in inward:
            # compared as Python floats (float64): a numpy float32 against a Python float would
            # round the limit to float32 first and hide the excess
            got = float(lit)
            assert (got >= value if inward[name] > 0 else got <= value), (name, consts[name], value)
            # and the literal is the float32 nearest the limit on that side
            step = float(np.nextafter(lit, np.float32(-inward[name] * np.inf)))
            assert (step < value if inward[name] > 0 else step > value), name
        else:
            assert lit == np.float32(value), (name, consts[name], value)
    assert consts["ND"] == "5" and consts["PREVIEW"] == "0"
    assert "CONST num ND2 := ND + 2;" in text and "VAR num uh{ND2};" in text


def test_header_names_version_job_hash_and_design():
    job = load_job("fig7_constant")
    text = render(job)
    head = text.split("ENDMODULE")[0][:3000]
    assert f"fswgen {__version__} from generator/jobs/fig7_constant.toml" in head
    assert f"Job hash {job.source_hash}" in head
    assert "DO NOT EDIT BY HAND" in head
    assert "Gains (eq. 23): g1 -0.74003255, g2 0.67761874, g3 -0.02324966" in head
    assert "Desired poles: tau 0.9 s, wn 20 rad/s, zeta 0.9" in head
    assert "Limits: depth 4.17 to 4.8 mm, rate 0.5 mm/s" in head
    assert str(REPO_ROOT) not in text


def test_same_input_same_bytes_and_no_timestamp():
    a, b = render(load_job("fig9_sine")), render(load_job("fig9_sine"))
    assert a == b
    assert "\r" not in a and a.endswith("ENDMODULE\n")
    assert not re.search(r"20\d\d-\d\d-\d\d|\d\d:\d\d:\d\d", a)


TRAP_GUARDS = [
    "IF fault <> 0 RETURN;",
    "IF ClkRead(clk_weld) - (k + 1) * T_S > LATE_S overruns := overruns + 1;",
    "y := F_SCALE * AInput(aiFswForce) + F_OFFSET;",
    # "not inside": a NaN reading trips it (issue 9); such a reading is logged as Y_UNREADABLE
    "IF NOT (y >= SENSOR_MIN AND y <= SENSOR_MAX) THEN", "fault := 1;",
    "IF NOT (Abs(y) < Y_LOGGABLE) y := Y_UNREADABLE;",
    "ELSEIF y > F_ABORT THEN", "fault := 3;",
    "ELSE", "IF k > 0 AND y = y_last THEN", "n_same := n_same + 1;", "ELSE", "n_same := 0;", "ENDIF",
    "y_last := y;", "IF n_same >= FROZEN_N - 1 fault := 2;", "ENDIF",
    "IF fault <> 0 THEN", "FaultStop;", "RETURN;", "ENDIF",
]
TRAP_ORDER = [
    "IF k = 0 THEN", "f_hat := y;", "p_kf := KF_P0;", "ENDIF",
    "f_pred := KF_PHI * f_hat;",
    "p_pred := KF_PHI2 * p_kf + KF_Q;",
    "kg := p_pred / (p_pred + KF_R);",
    "f_hat := f_pred + kg * (y - f_pred);",
    "p_kf := (1 - kg) * p_pred;",
    "r_2 := r_1;", "r_1 := r_0;", "r_0 := r_n;", "r_n := RefAt(k + 1 + PREVIEW);",
    "e1 := -A1 * e1_1 - A2 * e1_2 + KB1 * (uh{1} - uh{ND1}) + KB2 * (uh{2} - uh{ND2});",
    "e := r_0 - f_hat - e1;",
    "ff := r_n + AM1 * r_0 + A2MA1 * r_1 - A2 * r_2;",
    "fb := G1 * e + G2 * e_1 + G3 * e_2;",
    "u := (KB1MKB2 * uh{1} + KB2 * uh{2} + ff - fb) / KB1;",
    "IF u > 0 THEN", "d := Pow(u, INV_GAMMA);", "limited := 0;", "ELSE", "d := D_MIN;", "limited := 1;", "ENDIF",
    "d_free := d;",
    "IF d > D_MAX THEN", "d := D_MAX;", "ELSEIF d < D_MIN THEN", "d := D_MIN;", "ENDIF",
    "dd := d - d_prev;",
    "IF dd > DD_MAX THEN", "d := d_prev + DD_MAX;", "ELSEIF dd < -DD_MAX THEN", "d := d_prev - DD_MAX;", "ENDIF",
    "IF d <> d_free limited := 1;", "IF limited = 1 THEN", "u := Pow(d, GAMMA);", "ENDIF",
    "corr_ofs.z := CORR_SIGN * (d - D0);", "CorrWrite cd_depth, corr_ofs;",
    # the CorrRead check (issue 9): on a robot that adds, put the tool back at d_prev and stop
    "corr_now := CorrRead();", "IF NOT (corr_now.z = corr_ofs.z) THEN",
    "fault := 4;", "corr_ofs.z := CORR_SIGN * (d_prev - D0) - corr_now.z;", "CorrWrite cd_depth, corr_ofs;",
    "FaultStop;", "RETURN;", "ENDIF",
    "FOR i FROM ND2 TO 2 STEP -1 DO", "j := i - 1;", "uh{i} := uh{j};", "ENDFOR", "uh{1} := u;",
    "e1_2 := e1_1;", "e1_1 := e1;", "e_2 := e_1;", "e_1 := e;", "d_prev := d;",
]


def trap_statements(text):
    body = text.split("  TRAP TrSample\n")[1].split("  ENDTRAP")[0]
    return [ln.strip() for ln in body.splitlines() if ln.strip() and not ln.strip().startswith("!")]


def test_trap_is_controller_step_statement_by_statement():
    stmts = trap_statements(render(load_job("fig7_constant")))
    assert stmts[0] == "VAR num j;"
    # the guards of Controller.step come first (the reading is checked before it is used)
    assert stmts[1:1 + len(TRAP_GUARDS)] == TRAP_GUARDS
    n = 1 + len(TRAP_GUARDS)
    assert stmts[n:n + len(TRAP_ORDER)] == TRAP_ORDER
    rest = stmts[n + len(TRAP_ORDER):]
    assert rest[0].startswith("IF log_ok Write log_io, NumToStr(k, 0) + \",\" + NumToStr(k * T_S, 2)")
    assert rest[-1] == "k := k + 1;"


def test_init_is_controller_start():
    text = render(load_job("fig7_constant"))
    init = text.split("  PROC InitCtrl()\n")[1].split("  ENDPROC")[0]
    for stmt in ("u0 := Pow(D0, GAMMA);", "uh{i} := u0;", "r_n := RefAt(PREVIEW);", "r_0 := RefAt(PREVIEW - 1);",
                 "r_1 := RefAt(PREVIEW - 2);", "r_2 := 0;", "d_prev := D0;", "k := 0;", "e1_1 := 0;", "e_2 := 0;"):
        assert f"    {stmt}\n" in init, stmt


def test_log_header_columns_decimals_and_string_lengths():
    for path in sorted(RAPID_OUT.glob("*.mod")):
        text = path.read_text()
        for s in strings_of(text):
            assert len(s) <= 80, (path.name, s)
        assert '"# hash=' in text and '"# v_mm_s=' in text and '"# spindle_rpm=' in text
    fig7 = (RAPID_OUT / "fig7_constant.mod").read_text()
    assert f'Write log_io, "{",".join(LOG_COLUMNS)}";' in fig7
    assert LOG_COLUMNS == ("k", "t_s", "F_raw_kN", "F_hat_kN", "r_kN", "e1_kN", "e_kN", "u", "d_cmd_mm", "limited",
                           "fault", "overruns")
    logged = re.findall(r"NumToStr\(([^,]+), (\d)\)", fig7.split("  TRAP TrSample")[1])
    assert logged == [("k", "0"), ("k * T_S", "2"), ("y", "6"), ("f_hat", "6"), ("r_0", "6"), ("e1", "6"),
                      ("e", "6"), ("u", "4"), ("d", "6"), ("limited", "0"), ("fault", "0"), ("overruns", "0")]
    # three Write pieces per sample line (each within 80 characters), in the TRAP and in FaultStop
    assert fig7.count("\\NoNewLine;") == 4
    st = (RAPID_OUT / "steptest_run1.mod").read_text()
    assert 'Write log_io, "k,t_s,F_raw_kN,d_cmd_mm";' in st
    assert re.findall(r"NumToStr\(([^,]+), (\d)\)", st.split("  TRAP TrSample")[1]) == [
        ("k", "0"), ("k * T_S", "2"), ("y", "6"), ("d", "6")]


def test_log_pieces_stay_within_80_characters_at_the_assumed_width():
    cols = [(c, c, LOG_DECIMALS[c]) for c in LOG_COLUMNS] * 3
    pieces = log_pieces(cols)
    assert [p["newline"] for p in pieces][-1] is True and not any(p["newline"] for p in pieces[:-1])
    for p in pieces:
        decs = [int(d) for d in re.findall(r"NumToStr\(\w+, (\d)\)", " ".join(p["lines"]))]
        worst = sum(1 + 7 + (1 + d if d else 0) + 1 for d in decs)
        assert worst <= 81  # the last value of a row has no comma
    assert sum(len(re.findall("NumToStr", " ".join(p["lines"]))) for p in pieces) == 3 * len(LOG_COLUMNS)


def test_preview_logs_r_of_k_and_reads_ahead():
    text = render(job_from("fig9_sine", lambda r: r.setdefault("design", {}).update(preview_samples=5)))
    assert consts_of(text)["PREVIEW"] == "5"
    assert "NumToStr(RefAt(k), 6)" in text and "NumToStr(r_0, 6)" not in text


@pytest.mark.parametrize("ref,lines", [
    ({"kind": "sinusoid", "mean_kN": 3.6, "amplitude_kN": 0.4, "frequency_Hz": 0.2},
     ["CONST num REF_DEG_K := 7.2;", "CONST num REF_PERIOD := 50;", "kk := kk MOD REF_PERIOD;",
      "angle := kk * REF_DEG_K + REF_PHASE;", "RETURN REF_MEAN + REF_AMP * Sin(angle);"]),
    ({"kind": "sinusoid", "mean_kN": 3.6, "amplitude_kN": 0.4, "frequency_Hz": 0.17, "phase_deg": 30.0},
     ["CONST num REF_DEG_K := 6.12;", "CONST num REF_PHASE := 30;"]),
    ({"kind": "triangle", "mean_kN": 3.6, "amplitude_kN": 0.4, "frequency_Hz": 0.1, "phase_deg": 90.0},
     ["CONST num REF_CYC_K := 0.01;", "CONST num REF_PHASE := 0.25;", "CONST num REF_PERIOD := 100;",
      "fl := Trunc(ph);", "IF fl > ph fl := fl - 1;", "tri := 2 - 4 * ph;", "RETURN REF_MEAN + REF_AMP * tri;"]),
    ({"kind": "steps", "levels_kN": [3.0, 4.2], "durations_s": [0.5, 2.04]},
     ["CONST num REF_END{REF_N} := [5, 25];", "CONST num REF_LEVEL{REF_N} := [3, 4.2];",
      "IF kk < REF_END{i} RETURN REF_LEVEL{i};"]),
    ({"kind": "table", "values_kN": [3.0 + 0.1 * i for i in range(10)]},
     ["CONST num REF_N := 10;", "kk := REF_N - 1;", "idx := kk + 1;", "RETURN REF_TABLE{idx};",
      "CONST num REF_TABLE{REF_N} := [3, 3.1, 3.2, 3.3, 3.4, 3.5, 3.6, 3.7,"]),
    ({"kind": "constant", "level_kN": 3.7}, ["CONST num REF_LEVEL := 3.7;", "RETURN REF_LEVEL;"]),
])
def test_reference_func_per_kind(ref, lines):
    text = render(job_from("fig9_sine", lambda r: r.update(reference=ref)))
    for line in lines:
        assert line in text, line
    assert ("IF kk < 0 kk := 0;" in text) == (ref["kind"] != "constant")
    if ref["kind"] == "sinusoid" and ref["frequency_Hz"] == 0.17:
        assert "MOD" not in text.split("FUNC num RefAt")[1].split("ENDFUNC")[0]


@pytest.mark.parametrize("robot,expect", [
    ({}, ["corr_ofs.z := CORR_SIGN * (d - D0);", "CONST num CORR_SIGN := -1;",
          "MoveL Offs(P_END, 0, 0, CORR_SIGN * D0), V_WELD, fine, tool0 \\WObj:=wobj0 \\Corr;",
          'CONST string LOG_DEVICE := "HOME:";', 'CONST string LOG_FILE := "fig7_constant.csv";']),
    # (the safety envelope allows the depth along z only, deeper = -z: generator/envelope.py T2)
    ({"corr_axis": "z", "corr_sign": -1, "corr_mode": "incremental", "tool": "tFsw", "wobj": "wPlate",
      "force_signal": "aiJr3Fz", "log_device": "TEMP:", "log_file": "run.csv", "start_mm": [10, 20.5, 30],
      "end_mm": [210, 20.5, 30]},
     ["corr_ofs.z := CORR_SIGN * (d - d_prev);", "CONST num CORR_SIGN := -1;",
      "MoveL Offs(P_END, 0, 0, CORR_SIGN * D0), V_WELD, fine, tFsw \\WObj:=wPlate \\Corr;",
      "y := F_SCALE * AInput(aiJr3Fz) + F_OFFSET;", 'CONST string LOG_DEVICE := "TEMP:";',
      "CONST robtarget P_START := [[10, 20.5, 30], [0, 1, 0, 0], [0, 0, 0, 0], [9E+09,"]),
])
def test_robot_section_reaches_the_module(robot, expect):
    text = render(job_from("fig7_constant", lambda r: r.update(robot=robot)))
    for line in expect:
        assert line in text, line
    main_body = text.split("PROC main()")[1].split("ENDPROC")[0]
    order = ["OpenLog;", "MoveJ Offs(P_START", "MoveL Offs(P_START", "WaitTime DWELL_S;", "InitCtrl;", "CorrCon",
             "CONNECT ir_sample WITH TrSample;", "ITimer T_S, ir_sample;", "\\Corr;", "IDelete ir_sample;",
             "V_RETRACT, fine", "Close log_io;", "CorrDiscon cd_depth;"]
    pos = [main_body.index(o) for o in order]
    assert pos == sorted(pos)


def test_one_value_change_is_a_small_readable_diff():
    a = render(load_job("fig7_constant")).splitlines()
    b = render(job_from("fig7_constant", lambda r: r.setdefault("design", {}).update(zeta=0.8))).splitlines()
    changed = [ln for ln in difflib.unified_diff(a, b, lineterm="", n=0)
               if ln[:1] in "+-" and not ln.startswith(("+++", "---"))]
    assert 6 <= len(changed) <= 30, changed
    allowed = ("Job hash", "# hash=", "Desired poles", "Closed-loop poles", "Gains (eq. 23)",
               "CONST num G1 ", "CONST num G2 ", "CONST num G3 ",
               "worst rho", " unstable, ", "Nominal loop")  # the robust verdict follows the gains
    for ln in changed:
        assert any(key in ln for key in allowed), ln


# ----------------------------------------------------------------- step tests
@pytest.mark.parametrize("run", range(1, 11))
def test_steptest_jobs_follow_table1(run):
    job = load_job(f"steptest_run{run}")
    v, w, _ = TABLE1[run]
    assert job.kind == "steptest"
    assert (job["process"]["v_mm_s"], job["process"]["spindle_rpm"]) == (v, w)
    levels = job["steptest"]["depth_levels_mm"]
    assert min(levels) == 4.191 and max(levels) == 4.716
    assert levels[0] == levels[4] and levels[1] == levels[3]


def test_steptest_module_and_depth_schedule():
    job = load_job("steptest_run1")
    text = render(job)
    assert "CONST num ST_DEPTH{ST_N} := [4.191, 4.454, 4.716, 4.454, 4.191];" in text
    assert "CONST num ST_END{ST_N} := [100, 200, 300, 400, 500];" in text
    # 0.5 mm/s * 0.1 s, rounded inward: 0.05 is 0.0500000007 in float32, the float32 below it is
    # 0x3D4CCCCC = 13421772 * 2^-28 = 0.04999999701976776
    assert consts_of(text)["D0"] == "4.191" and consts_of(text)["DD_MAX"] == "0.049999997"
    assert float(np.float32(0.049999997)) == 13421772 * 2.0**-28 < 0.05
    assert "d := DepthAt(k);" in text and "CorrWrite cd_depth, corr_ofs;" in text
    d = steptest_depths_f32(job, 520)
    f = np.float32
    assert d[0] == d[99] == f(4.191)
    assert d[100] == f(f(4.191) + f(0.049999997))  # the rate limit ramps the step
    assert d[105] == f(4.454) and d[104] < f(4.454)  # 0.263 mm at 0.05 mm per sample: 6 samples
    assert d[519] == f(4.191)


@pytest.mark.parametrize("mutate,message", [
    (lambda r: r.update(filter={"R_kN2": 0.01}), "steptest_run1.toml: filter: not used by a job of kind 'steptest'"),
    (lambda r: r["steptest"].update(depth_levels_mm=[4.191, 5.0, 4.5, 4.5, 4.5]), "steptest.depth_levels_mm[1]: 5 is outside"),
    (lambda r: r["steptest"].update(durations_s=[10.0]), "steptest.durations_s: has 1 values"),
    (lambda r: r.update(robot={"end_mm": [50.0, 0.0, 0.0]}), "robot.end_mm: the traverse lasts 19.23 s"),
])
def test_bad_steptest_jobs_refused(mutate, message):
    with pytest.raises(JobError) as exc:
        job_from("steptest_run1", mutate)
    assert message in str(exc.value)


# ----------------------------------------------------------------- targets and refusals
def test_s4c_module_header_and_restrictions(tmp_path):
    def to_s4c(r):
        r["job"]["target"] = "s4c"
        r["robot"] = {"log_device": "ram1disk:"}
    text = render(job_from("fig9_sine", to_s4c))
    assert text.startswith("%%%\n  VERSION:1\n  LANGUAGE:ENGLISH\n%%%\n\nMODULE FswFig9\n")
    code = "\n".join(ln.split("!")[0] for ln in text.splitlines())
    assert not re.search(r"\b(dnum|Min|Max)\b", code, re.I)
    idents = set(re.findall(r"\b[A-Za-z]\w*\b", re.sub(r'"[^"]*"', "", code)))
    assert max(len(i) for i in idents) <= 16
    assert 'CONST string LOG_DEVICE := "ram1disk:";' in text
    body = tmp_path / "s4c_body.mod"  # rapidchecker's grammar has no %%% header: check the module itself
    body.write_text(text.split("%%%\n\n", 1)[1])
    r = subprocess.run([sys.executable, "-m", "rapidchecker", str(body)], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stdout


@pytest.mark.parametrize("mutate,message", [
    (lambda r: r["job"].update(target="s4c"), "robot.log_device: required for target s4c"),
    (lambda r: (r["job"].update(target="s4c"), r.update(robot={"log_device": "HOME:"})), "robot.log_device: HOME:"),
    (lambda r: (r["job"].update(target="s4c", module="FswFig9Sinusoid01"), r.update(robot={"log_device": "ram1disk:"})),
     "job.module: 'FswFig9Sinusoid01' has 17 characters, s4c allows at most 16"),
    (lambda r: (r["job"].update(target="s4c"), r.update(robot={"log_device": "ram1disk:", "force_signal": "aiForceSensorJR3z"})),
     "robot.force_signal: 'aiForceSensorJR3z' has 17 characters"),
    (lambda r: r["job"].update(module="F" * 33), "job.module: '" + "F" * 33 + "' has 33 characters, irc5 allows at most 32"),
    (lambda r: r["job"].update(module="9Fig"), "job.module: '9Fig' must start with a letter"),
    (lambda r: r["job"].update(module="Trap"), "job.module: 'Trap' is a RAPID reserved word"),
    (lambda r: r["job"].update(module="RefAt"), "job.module: 'RefAt' is also a name inside the module"),
    (lambda r: r["job"].update(module="ref_at"), None),
    (lambda r: r.update(robot={"force_signal": "D_PREV"}), "robot.force_signal: 'D_PREV' is also a name the module declares"),
    (lambda r: r.update(robot={"tool": "tool-1"}), "robot.tool: 'tool-1' may hold only letters"),
    (lambda r: r["job"].update(description="two\nlines"), "job.description: character '\\n' is not printable ASCII"),
    (lambda r: r.update(robot={"log_file": "a\"b.csv"}), "robot.log_file: log file 'a\"b.csv': a plain file name"),
    (lambda r: r.update(robot={"log_file": "x" * 81}), "robot.log_file: 81 characters, RAPID strings hold at most 80"),
    (lambda r: r.update(robot={"corr_sign": 0}), "robot.corr_sign: must be -1 or 1, got 0"),
    (lambda r: r.update(robot={"orient_quat": [0, 1, 1, 0]}), "robot.orient_quat: must be a unit quaternion"),
    (lambda r: r.update(robot={"start_mm": [0, 0]}), "robot.start_mm: needs 3 values, got 2"),
])
def test_jobs_the_target_cannot_express_are_refused(mutate, message):
    if message is None:  # a valid, unused name renders
        assert "MODULE ref_at" in render(job_from("fig9_sine", mutate))
        return
    with pytest.raises(JobError) as exc:
        render(job_from("fig9_sine", mutate, name="bad"))
    assert message in str(exc.value), str(exc.value)
    assert "\n" not in str(exc.value)


# ----------------------------------------------------------------- command line
def test_cli_generate_check_and_atomicity(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["generate", "--out", str(out)]) == 0
    names = sorted(p.name for p in out.glob("*.mod"))
    assert names == sorted(p.name for p in RAPID_OUT.glob("*.mod"))
    for n in names:
        assert (out / n).read_bytes() == (RAPID_OUT / n).read_bytes()
    assert main(["generate", "--check", "--out", str(out)]) == 0
    # a stale module: exit 1 and a unified diff naming the changed line
    mod = out / "fig8_steps.mod"
    mod.write_text(mod.read_text().replace("CONST num KF_R := 0.0152;", "CONST num KF_R := 0.0153;"))
    capsys.readouterr()
    assert main(["generate", "--check", "--out", str(out)]) == 1
    diff = capsys.readouterr().out
    assert "fig8_steps.mod (committed)" in diff and "fig8_steps.mod (regenerated)" in diff
    assert "-  CONST num KF_R := 0.0153;" in diff and "+  CONST num KF_R := 0.0152;" in diff
    # an orphan module is stale for the default job list
    mod.unlink()
    (out / "old_job.mod").write_text("MODULE Old\nENDMODULE\n")
    assert main(["generate", "--check", "--out", str(out)]) == 1
    assert "old_job.mod: no shipped job generates this module" in capsys.readouterr().out
    # one job fails to render: nothing is written, an existing module is untouched
    good = JOBS_DIR / "fig7_constant.toml"
    bad = tmp_path / "bad_s4c.toml"
    bad.write_text(good.read_text().replace('module = "FswFig7"', 'module = "FswFig7"\ntarget = "s4c"'))
    before = (out / "fig7_constant.mod").read_bytes()
    (out / "fig7_constant.mod").write_text("edited\n")
    assert main(["generate", "--out", str(out), str(good), str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad_s4c.toml: robot.log_device: required for target s4c" in err
    assert (out / "fig7_constant.mod").read_text() == "edited\n"
    assert not (out / "bad_s4c.mod").exists()
    assert main(["generate", "--out", str(out), str(good)]) == 0
    assert (out / "fig7_constant.mod").read_bytes() == before
    assert not list(out.glob(".*.tmp"))


def test_cli_generate_check_passes_on_the_committed_modules():
    r = subprocess.run([sys.executable, "-m", "fswgen.cli", "generate", "--check"], capture_output=True,
                       text=True, cwd=REPO_ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "16 module(s)" in r.stdout


def test_cli_bad_job_exit_2_one_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((JOBS_DIR / "steptest_run2.toml").read_text() + "\n[filter]\nR_kN2 = 0.01\n")
    r = subprocess.run([sys.executable, "-m", "fswgen.cli", "generate", "--out", str(tmp_path), str(bad)],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip().endswith("bad.toml: filter: not used by a job of kind 'steptest'")
    assert not list(tmp_path.glob("*.mod"))


def test_written_files_get_the_ordinary_mode(tmp_path):
    import os
    import stat

    from fswgen.files import write_atomic

    umask = os.umask(0o022)
    try:
        write_atomic(tmp_path / "a.mod", "x")
        assert stat.S_IMODE((tmp_path / "a.mod").stat().st_mode) == 0o644
        os.chmod(tmp_path / "a.mod", 0o640)
        write_atomic(tmp_path / "a.mod", "y")  # an existing file keeps its mode
        assert stat.S_IMODE((tmp_path / "a.mod").stat().st_mode) == 0o640
    finally:
        os.umask(umask)


# ----------------------------------------------------------------- issue 9: plunge, retract, log name
def _speed(text, name):
    return float(re.search(rf"CONST speeddata {name} := \[([^,]+),", text).group(1))


def test_plunge_and_exit_never_faster_than_the_depth_rate_whatever_the_job_says():
    # finding: plunge_speed_mm_s = 5 was accepted, ten times the 0.5 mm/s limit; a job may be refused
    # for it at load, and the module uses min(plunge speed, depth rate) in any case
    job = load_job("fig7_constant")
    job["robot"]["plunge_speed_mm_s"] = 5.0  # past the loader, as a job it could not refuse
    job["limits"]["depth_rate_mm_s"] = 0.3
    text = render(job)
    assert _speed(text, "V_PLUNGE") == 0.3 and _speed(text, "V_RETRACT") == 5.0
    lines = [ln.strip() for ln in text.splitlines()]
    plunge = "MoveL Offs(P_START, 0, 0, CORR_SIGN * D0), V_PLUNGE, fine, tool0 \\WObj:=wobj0;"
    exit_ = "MoveL Offs(p_here, 0, 0, -CORR_SIGN * d_prev), V_PLUNGE, fine, tool0 \\WObj:=wobj0;"
    up = "MoveL Offs(p_here, 0, 0, -CORR_SIGN * (APPROACH_MM + d_prev)), V_RETRACT, fine, tool0 \\WObj:=wobj0;"
    assert plunge in lines
    # out of the plate at V_PLUNGE first, then up to the approach height at V_RETRACT
    assert lines.index(exit_) + 1 == lines.index(up)
    job["robot"]["plunge_speed_mm_s"] = 0.2  # slower than the rate: the job's speed
    assert _speed(render(job), "V_PLUNGE") == 0.2


def test_steptest_plunge_and_exit_within_the_depth_rate():
    job = load_job("steptest_run1")
    job["robot"]["plunge_speed_mm_s"] = 4.0
    text = render(job)
    assert _speed(text, "V_PLUNGE") == job["limits"]["depth_rate_mm_s"]
    assert "MoveL Offs(p_here, 0, 0, -CORR_SIGN * d_prev), V_PLUNGE, fine" in text


@pytest.mark.parametrize("length", [10, 50, 51, 80])
def test_log_open_error_message_fits_a_rapid_string_for_any_name(length):
    # finding: with log_file longer than 50 characters the OpenLog ERROR handler failed with
    # ERR_STRTOOLONG ("FSW: cannot open the log file " is 30 characters)
    job = load_job("fig7_constant")
    name = "x" * (length - 4) + ".csv"
    job["robot"]["log_file"] = name
    text = render(job)
    handler = text.split("  PROC OpenLog()")[1].split("  ENDPROC")[0].split("  ERROR")[1]
    tp = [ln.strip() for ln in handler.splitlines() if ln.strip().startswith("TPWrite")]
    if 30 + length <= 80:
        assert tp == ['TPWrite "FSW: cannot open the log file " + LOG_FILE;']
    else:
        assert tp == ['TPWrite "FSW: cannot open the log file";', "TPWrite LOG_FILE;"]


def test_corrread_check_per_declared_mode():
    # absolute: CorrRead must be the offset just written, exactly; on a robot that adds, the write
    # that puts the tool back is the difference. incremental: the sum within CORR_TOL; on a robot
    # that replaces, the write is the held depth's whole offset
    absolute = render(load_job("fig7_constant"))
    assert "IF NOT (corr_now.z = corr_ofs.z) THEN" in absolute and "CORR_TOL" not in absolute
    assert "corr_ofs.z := CORR_SIGN * (d_prev - D0) - corr_now.z;" in absolute
    incr = render(job_from("fig7_constant", lambda r: r.setdefault("robot", {}).update(corr_mode="incremental")))
    assert "CONST num CORR_TOL := 0.001;" in incr
    assert "IF NOT (Abs(corr_now.z - CORR_SIGN * (d - D0)) <= CORR_TOL) THEN" in incr
    assert "      corr_ofs.z := CORR_SIGN * (d_prev - D0);\n" in incr
