"""`fswgen verify`: check that each module is the one its job generates, run it in the interpreter and compare
with the reference model (fswgen.verification; the report formats what is printed)."""

from __future__ import annotations

from fswgen.cli.common import RunInputError


def register(sub) -> None:
    v = sub.add_parser("verify", help="check that modules are their jobs' text, run them in the interpreter and"
                                       " compare with the reference model")
    v.add_argument("modules", nargs="*", help="default: every module in the project's output folder (rapid_out/)")
    v.add_argument("--job", help="compare against this job instead of the one in the module header")
    v.add_argument("--seed", type=int, help="plant noise seed (default: the job's)")
    v.add_argument("--edited", action="store_true",
                   help="a hand-edited module: run and compare its behaviour although its text is not its job's"
                        " module (the verdict says it is NOT PROVEN, exit 1 unless --accept-edited)")
    v.add_argument("--accept-edited", action="store_true",
                   help="with --edited: exit 0 when the hand-edited module behaves as its job's (still not proven)")
    v.add_argument("--json", action="store_true")
    v.set_defaults(func=cmd_verify)


def cmd_verify(args) -> int:
    import json
    from pathlib import Path

    from fswgen.project import shown
    from fswgen.verification.verify import VerifyInputError, default_modules, default_out_dir, verify_modules

    if args.accept_edited and not args.edited:
        raise RunInputError("--accept-edited: only with --edited")
    modules = [Path(m) for m in args.modules] or default_modules()
    if not modules:
        raise RunInputError(f"no modules to verify ({shown(default_out_dir())}/ is empty)")
    try:
        reports, stopped = verify_modules(modules, Path(args.job) if args.job else None, seed=args.seed,
                                          edited=args.edited)
    except VerifyInputError as exc:
        raise RunInputError(str(exc)) from None
    if args.json:
        print(json.dumps([r.to_dict() for r in reports]
                         + [{"module": str(m), "ok": False, "error": str(e)} for m, e in stopped], indent=2))
    else:
        for m, exc in stopped:
            print(f"FAIL {m}: the module stopped: {exc}")
        for r in reports:
            print("\n".join(r.lines()))
            if r.hand_edited and r.edited and r.passed(args.accept_edited):
                print("     accepted (--accept-edited): it behaves as its job's module, but this file is not proven")
    return 0 if all(r.passed(args.accept_edited) for r in reports) and not stopped else 1
