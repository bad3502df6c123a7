"""Interpreter speed with the plant: traps per second for the Fig. 7 module over a 600 s weld.

    python benchmarks/interpreter.py [--seconds 600] [--repeat 5] [--json]

The module is rendered in memory (fswgen.codegen.render) from a variant of the shipped job
generator/jobs/fig7_constant.toml whose weld path is long enough for the requested traverse:
robot.end_mm = robot.start_mm + seconds * process.v_mm_s along x (the shipped 200 mm path is
~92 s at 2.18 mm/s). It runs in the virtual cell (fswgen.reference.cell.run_cell: the RAPID
interpreter wired to the job's simulated plant, seed from the job), as `fswgen run` and
`fswgen verify` run it.

In the same process, interleaved with the interpreter runs, the reference model does the same
number of samples: fswgen.reference.simulate.closed_loop with fswgen.reference.tracking_controller.Controller in
float32 and the same plant (one Controller.step plus one plant sample per sample, and the
trace bookkeeping of closed_loop). `ratio_to_reference` is the interpreter's time per sample
(run_cell: trap, hooks, plant, clock) over the reference model's.

Each figure is the median of --repeat runs (time.perf_counter around run_cell or
closed_loop; loading and compiling the module is reported separately).
"""

from __future__ import annotations

import argparse
import tomllib

from _common import emit_json, machine, machine_lines, median, timed  # noqa: E402  (sets sys.path)
from fswgen.job import find_job, validate  # noqa: E402
from fswgen.codegen.render import render  # noqa: E402
from fswgen.reference.cell import run_cell  # noqa: E402
from fswgen.reference.rapid import load_program  # noqa: E402
from fswgen.reference.simulate import closed_loop  # noqa: E402

TARGET_TRAPS_PER_S = 50_000
TARGET_RATIO = 3.0


def long_job(seconds: float, name: str = "fig7_constant"):
    """The shipped job with its weld path stretched to `seconds` of traverse."""
    path = find_job(name)
    raw = tomllib.loads(path.read_text(encoding="utf-8"))
    job0 = validate(raw, path)
    start = [float(x) for x in job0["robot"]["start_mm"]]
    v = job0["process"]["v_mm_s"]
    end = [start[0] + seconds * v, start[1], start[2]]
    raw.setdefault("robot", {})["end_mm"] = end
    return validate(raw, path), end


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=600.0, help="weld traverse to simulate (default 600 s)")
    ap.add_argument("--repeat", type=int, default=5, help="repetitions; the median is reported (default 5)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    job, end = long_job(args.seconds)
    t_render, text = timed(render, job)
    t_load, program = timed(load_program, text, "fig7_constant_long.mod", target=job["job"]["target"])
    wiring = job.wiring()

    def interp():
        plant = job.plant()
        return timed(run_cell, program, wiring, plant)

    def reference(n):
        ctrl = job.controller(precision="float32")
        plant = job.plant()
        return timed(closed_loop, ctrl, plant, n)

    interp()  # warm-up (imports, first-call costs)
    t_int, t_ref, traps = [], [], None
    for _ in range(max(1, args.repeat)):
        dt, run = interp()
        t_int.append(dt)
        n = run.result.traps_run.get(wiring.sample_trap, 0)
        if traps is None:
            traps = n
        dr, trace = reference(traps)
        t_ref.append(dr)
    lines_logged = run.file_text(job["robot"]["log_file"] or f"{job['job']['name']}.csv") or ""
    ti, tr = median(t_int), median(t_ref)
    per_trap = ti / traps
    per_ref = tr / traps
    out = {
        "traps_per_s": traps / ti,
        "ratio_to_reference": per_trap / per_ref,
        "traps": traps,
        "weld_s": args.seconds,
        "interpreter_s": ti,
        "interpreter_us_per_trap": per_trap * 1e6,
        "reference_s": tr,
        "reference_us_per_sample": per_ref * 1e6,
        "repeat": len(t_int),
        "interpreter_runs_s": t_int,
        "reference_runs_s": t_ref,
        "render_s": t_render,
        "load_compile_s": t_load,
        "overruns": run.result.overruns,
        "log_lines": lines_logged.count("\n"),
        "module": "fig7_constant rendered with robot.end_mm = " + str(end),
        "targets": {"traps_per_s_min": TARGET_TRAPS_PER_S, "ratio_max": TARGET_RATIO,
                    "traps_per_s_ok": traps / ti >= TARGET_TRAPS_PER_S,
                    "ratio_ok": per_trap / per_ref <= TARGET_RATIO},
        "machine": machine(),
    }
    if args.json:
        emit_json(out)
        return 0
    for line in machine_lines(out["machine"]):
        print(line)
    print(f"module    fig7_constant, weld path to {end[0]:g} mm ({args.seconds:g} s at "
          f"{job['process']['v_mm_s']:g} mm/s), rendered in memory; render {t_render * 1e3:.0f} ms, "
          f"load+compile {t_load * 1e3:.0f} ms")
    print(f"run       {traps} traps, {out['log_lines']} log lines, {run.result.overruns} overrun(s); "
          f"median of {len(t_int)} runs")
    print(f"interp    {ti:.3f} s = {per_trap * 1e6:.2f} us/trap = {traps / ti:,.0f} traps/s "
          f"(target >= {TARGET_TRAPS_PER_S:,}: {'ok' if out['targets']['traps_per_s_ok'] else 'NOT MET'})")
    print(f"reference {tr:.3f} s = {per_ref * 1e6:.2f} us/sample (Controller float32 + plant, closed_loop)")
    print(f"ratio     {per_trap / per_ref:.2f} x the reference model per sample "
          f"(target <= {TARGET_RATIO:g}: {'ok' if out['targets']['ratio_ok'] else 'NOT MET'})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
