"""Each guard of the weld module, tripped by a faulty plant in the interpreter (issue 6)."""

import copy
import tomllib
from dataclasses import replace

import pytest

from generator import config
from generator.job import JOBS_DIR, load_job, validate
from generator.logs import parse_log
from generator.render import render
from reference.cell import run_cell
from reference.plant import Plant
from reference.rapid import load_program

JOB = load_job("fig7_constant")
PROGRAM = load_program((JOBS_DIR.parent.parent / "rapid_out" / "fig7_constant.mod").read_text(), "fig7_constant.mod")
LOG = "fig7_constant.csv"


def faulty(job=JOB, **opts):
    pr = job["process"]
    return Plant(job.dynamic_model(), job.static_model(), pr["v_mm_s"], job.spindle_krpm,
                 replace(config.plant_config(job), **opts), seed=3)


def run(plant, program=PROGRAM, job=JOB, **vc):
    r = run_cell(program, config.wiring(job), plant, **vc)
    log = parse_log(r.result.files[LOG], LOG) if LOG in r.result.files else None
    return r, log


def assert_stopped_and_retracted(r, log, code, k_fault):
    fault = log.column("fault")
    assert fault[-1] == code and all(f == 0 for f in fault[:-1])
    assert log.column("k")[-1] == k_fault
    d = log.column("d_cmd_mm")
    assert d[-1] == d[-2]  # the depth is held: the fault sample repeats the last command
    assert len(r.offsets_mm) == k_fault  # no correction written at or after the fault
    trav, retract = r.moves[2], r.moves[3]
    assert retract["t_start_s"] == pytest.approx(r.trap_start_s[-1])  # the traverse ended at the fault
    assert retract["target_mm"][:2] == pytest.approx(retract["start_mm"][:2])  # straight up
    assert retract["target_mm"][2] == pytest.approx(5.0, abs=1e-4)  # to the approach height
    assert retract["target_mm"][0] < trav["target_mm"][0] - 100  # well before the end of the weld


def test_sensor_out_of_range_holds_depth_stops_and_retracts():
    r, log = run(faulty(out_of_range_at_s=3.0, out_of_range_kN=8.0))
    assert_stopped_and_retracted(r, log, 1, 30)
    assert "FSW: force sensor out of range at sample 30" in r.result.tp_lines
    assert "FSW: weld stopped by a guard, tool retracted" in r.result.tp_lines


def test_sensor_reading_zero_is_out_of_range():
    # a disconnected sensor reads 0 kN, below guards.sensor_min_kN
    r, log = run(faulty(out_of_range_at_s=1.0, out_of_range_kN=0.0))
    assert_stopped_and_retracted(r, log, 1, 10)


def test_frozen_sensor_is_lost_after_frozen_samples_readings():
    n = JOB["guards"]["frozen_samples"]
    r, log = run(faulty(freeze_at_s=4.0))
    # readings 40, 41, ... are identical: the n-th identical one (k = 40 + n - 1) trips the guard
    assert_stopped_and_retracted(r, log, 2, 40 + n - 1)
    assert any("force sensor frozen" in line for line in r.result.tp_lines)
    y = log.column("F_raw_kN")
    assert len(set(y[40:])) == 1 and y[39] != y[40]


def test_force_above_maximum_retracts():
    r, log = run(faulty(out_of_range_at_s=2.5, out_of_range_kN=5.8))
    assert_stopped_and_retracted(r, log, 3, 25)
    assert any("force above maximum" in line for line in r.result.tp_lines)


def test_no_guard_trips_on_the_nominal_plant():
    r, log = run(config.plant(JOB))
    assert set(log.column("fault")) == {0.0}
    assert len(log) == 917 and r.moves[3]["target_mm"][0] == pytest.approx(200.0)


def test_u_not_positive_goes_to_the_shallow_limit_not_deeper():
    # a huge force offset makes the law ask for u <= 0: the depth only ever decreases to D_MIN
    raw = tomllib.loads((JOBS_DIR / "fig7_constant.toml").read_text())
    job = validate(raw, JOBS_DIR / "fig7_constant.toml")
    # guards beyond the safety envelope (a job may not ask for them), set past the loader: this test is
    # about the law, and the 7.7 kN the offset gives must not trip the 6 kN machine-maximum guards
    job.sections["guards"].update(sensor_max_kN=10.0, force_abort_kN=9.9)
    program = load_program(render(job), "fig7_u.mod")
    r, log = run(faulty(job, offset_kN=4.0), program=program, job=job)
    d, u = log.column("d_cmd_mm"), log.column("u")
    assert min(u) == pytest.approx(4.17 ** 2.65, rel=1e-4)  # the history holds the applied depth's u
    assert all(b <= a + 1e-9 for a, b in zip(d, d[1:]))  # never plunges deeper
    assert d[-1] == pytest.approx(4.17)
    assert set(log.column("limited")) == {1.0}


def test_trap_overrun_is_counted_and_logged():
    # a robot whose trap takes 0.15 s for a 0.1 s period: every sample after the first is late
    r, log = run(config.plant(JOB), trap_statement_cost_s=2e-3, trap_time_advances_clock=True)
    over = log.column("overruns")
    assert over[0] == 0 and over[-1] > 0.5 * len(log)
    assert all(b >= a for a, b in zip(over, over[1:]))
    assert r.result.overruns > 0  # the interpreter's cost model agrees


def test_log_that_cannot_be_opened_stops_the_weld_before_it_starts():
    r, log = run(config.plant(JOB), devices=("USB:",))  # HOME: is not there
    assert log is None
    assert r.moves == []  # the robot never moved
    assert r.result.tp_lines == ["FSW: cannot open the log file fig7_constant.csv",
                                 "FSW: no log file, the weld does not start"]


def test_log_optional_welds_without_a_log():
    raw = tomllib.loads((JOBS_DIR / "fig7_constant.toml").read_text())
    raw.setdefault("robot", {})["log_required"] = False
    job = validate(copy.deepcopy(raw), JOBS_DIR / "fig7_constant.toml")
    program = load_program(render(job), "fig7_nolog.mod")
    r, log = run(config.plant(job), program=program, job=job, devices=("USB:",))
    assert log is None and r.result.files == {}
    assert r.result.tp_lines == ["FSW: cannot open the log file fig7_constant.csv"]
    assert len(r.offsets_mm) == 917 and len(r.moves) == 4  # the weld ran
