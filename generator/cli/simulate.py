"""`fswgen simulate`: the reference closed loop on the job's simulated plant."""

from __future__ import annotations

from fswgen.cli.common import UsageError


def register(sub) -> None:
    s = sub.add_parser("simulate", help="the reference closed loop on the job's simulated plant")
    s.add_argument("job")
    s.add_argument("--seconds", type=float)
    s.add_argument("--seed", type=int)
    s.add_argument("--preview", type=int, help="override design.preview_samples")
    s.add_argument("--trace", help="write every sample to this CSV file")
    s.add_argument("--plot", help="write a Fig. 7-9 style plot to this PNG file")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_simulate)


def cmd_simulate(args) -> int:
    import json
    from pathlib import Path

    from fswgen.analysis.simulation import simulate_run, write_trace
    from fswgen.job import load_job

    job = load_job(args.job)
    seconds = args.seconds
    if seconds is not None and not (0 < seconds <= 3600):
        raise UsageError(f"--seconds: must be in (0, 3600], got {seconds:g}")
    if seconds is not None and job.samples(seconds) < 1:
        raise UsageError(f"--seconds: {seconds:g} s is less than one sample (T_s = {job.T_s:g} s)")
    metrics, trace = simulate_run(job, seconds, args.seed, args.preview)
    if args.trace:
        write_trace(Path(args.trace), trace)
    if args.plot:
        from fswgen.analysis.plots import plot_run

        plot_run(trace, Path(args.plot), title=f"{job.stem}: simulation", limits=job.limits.as_dict())
    if args.json:
        print(json.dumps(metrics, indent=2))
    else:
        print(f"{job.stem}: {metrics['samples']} samples, preview {metrics['preview_samples']}")
        forces = (("filtered force", metrics), ("measured force", metrics["measured"]), ("true force", metrics["true"]))
        for label, m in forces:
            print(f"  {label:15s} std {m['std_N']:6.1f} N ({m['std_pct']:.2f} %), MAE {m['mae_kN']:.4f} kN,"
                  f" max |err| {m['max_abs_err_kN']:.4f} kN")
        print(f"  depth at a limit {metrics['at_limit_fraction'] * 100:.1f} % of samples")
        for st in metrics.get("steps", []):
            settle = "not settled" if st["settling_time_s"] is None else f"settles in {st['settling_time_s']:.1f} s"
            print(f"  step at {st['t_s']:5.1f} s {st['from_kN']:.2f} -> {st['to_kN']:.2f} kN:"
                  f" overshoot {st['overshoot_pct']:.1f} %, {settle}")
    return 0
