"""`fswgen robustness`: the job's controller on the Table 2 run models."""

from __future__ import annotations

from fswgen.cli.common import DEFAULT_JOB


def register(sub) -> None:
    p = sub.add_parser("robustness", help="the job's controller on the Table 2 run models, nd +- 1, both hypotheses")
    p.add_argument("job", nargs="?", help=f"weld job (default {DEFAULT_JOB})")
    p.add_argument("--json", action="store_true")
    p.add_argument("--markdown", action="store_true", help="print the table as markdown")
    p.add_argument("--plot", metavar="OUT.png", help="the design: closed-loop responses and pole-zero map")
    p.set_defaults(func=cmd_robustness)


def cmd_robustness(args) -> int:
    import json

    from fswgen.analysis.robustness import design_responses, robustness, table_markdown
    from fswgen.job import load_job

    rep = robustness(args.job)
    if args.plot:
        from pathlib import Path

        from fswgen.analysis.plots import plot_design

        job = load_job(args.job or DEFAULT_JOB)
        plot_design(job.dynamic_model(), job.design(), design_responses(job), Path(args.plot),
                    title=f"{job.stem}: design on the job's model")
    if args.json:
        print(json.dumps(rep, indent=2))
    elif args.markdown:
        print(table_markdown(rep))
    else:
        print(f"controller of {rep['job']} on {len(rep['cases'])} plants (each cell: hypothesis filtered / raw)")
        print(table_markdown(rep).replace("|---|---|---|---|---|---|---|---|---|\n", ""))
        print(f"{rep['unstable']} of {len(rep['cases'])} cases unstable or not settled; {rep['linear_unstable']} with"
              " the"
              f" linear loop's spectral radius >= 1 (worst {rep['linear_worst_rho']:.4f}; bold)")
    return 0
