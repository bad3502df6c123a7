"""Wall time of the nonlinear robustness table (66 closed-loop runs of the Fig. 7 job).

    python benchmarks/robustness.py [--repeat 3] [--json]

Times ``fswgen robustness --json`` in process (job loading, the 66 plants, printing), median of the
repetitions, time.perf_counter. The test suite checks what the command reports, not how long it takes.
"""

from __future__ import annotations

import argparse
import contextlib
import io

from _common import emit_json, machine, machine_lines, median, timed  # noqa: E402  (sets sys.path)
from fswgen.cli import main as fswgen  # noqa: E402


def run_once() -> float:
    with contextlib.redirect_stdout(io.StringIO()):
        seconds, code = timed(fswgen, ["robustness", "--json"])
    if code != 0:
        raise SystemExit(f"fswgen robustness --json exited {code}")
    return seconds


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    times = [run_once() for _ in range(max(1, args.repeat))]
    result = {"machine": machine(), "seconds": median(times), "runs": times}
    if args.json:
        emit_json(result)
        return 0
    print("\n".join(machine_lines(result["machine"])))
    print(f"robustness fswgen robustness --json (fig7_constant, 66 cases): {result['seconds']:.2f} s, median of "
          f"{len(times)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
