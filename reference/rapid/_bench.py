"""Measure interpreter speed: timer traps per second for a ~60-statement controller trap.

    python -m fswgen.reference.rapid._bench [n_traps]

The trap resembles a discrete force controller: read a sensor, scale, filter, a difference
equation over coefficient and history arrays, saturation with IF/ELSE, a path correction and
one NumToStr/Write log line per sample.
"""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

BENCH_MOD = r"""
MODULE Bench
  CONST num Ts := 0.1;   ! the cyclic ITimer minimum
  VAR num a{3} := [1, -1.6, 0.64];
  VAR num b{3} := [0.02, 0.03, 0.01];
  VAR num u{3};
  VAR num e{3};
  VAR num k := 0;
  VAR num f := 0;
  VAR num ff := 0;
  VAR num fref := 1000;
  VAR num umax := 2;
  VAR num umin := -2;
  VAR num zc := 0;
  VAR num tmp;
  VAR num acc;
  VAR bool sat;
  VAR intnum tick;
  VAR corrdescr cd;
  VAR iodev log;
  VAR pos off;
  VAR string line;

  PROC main()
    Open "HOME:" \File:="bench.csv", log \Write;
    CorrCon cd;
    CONNECT tick WITH ctl;
    ITimer Ts, tick;
    WaitTime NTRAPS * Ts;
    IDelete tick;
    Close log;
  ENDPROC

  TRAP ctl
    k := k + 1;
    f := AInput(ai_force);
    f := f * 2.5 - 12.5;
    ff := 0.8 * ff + 0.2 * f;
    e{3} := e{2};
    e{2} := e{1};
    e{1} := fref - ff;
    u{3} := u{2};
    u{2} := u{1};
    acc := b{1} * e{1};
    acc := acc + b{2} * e{2};
    acc := acc + b{3} * e{3};
    acc := acc - a{2} * u{2};
    acc := acc - a{3} * u{3};
    tmp := acc / a{1};
    sat := FALSE;
    IF tmp > umax THEN
      tmp := umax;
      sat := TRUE;
    ELSEIF tmp < umin THEN
      tmp := umin;
      sat := TRUE;
    ELSE
      sat := FALSE;
    ENDIF
    u{1} := tmp;
    IF sat THEN
      zc := zc + 0;
    ELSE
      zc := zc + u{1} * Ts;
    ENDIF
    IF zc > 5 THEN
      zc := 5;
    ENDIF
    IF zc < -5 THEN
      zc := -5;
    ENDIF
    off.x := 0;
    off.y := 0;
    off.z := zc;
    CorrWrite cd, off;
    tmp := Abs(e{1});
    tmp := tmp + Abs(e{2});
    tmp := tmp + Abs(e{3});
    tmp := tmp / 3;
    acc := k MOD 10;
    IF acc = 0 THEN
      tmp := tmp * 1;
    ENDIF
    tmp := ff - fref;
    tmp := tmp * tmp;
    tmp := Sqrt(tmp);
    acc := u{1} + u{2};
    acc := acc + u{3};
    acc := acc / 3;
    tmp := tmp + acc * 0;
    tmp := tmp - 1;
    tmp := tmp + 1;
    acc := acc * 2;
    acc := acc / 2;
    tmp := zc + 0;
    tmp := tmp * 1;
    acc := ff * 1;
    acc := acc + 0;
    tmp := e{1} + 0;
    tmp := tmp + u{1};
    line := NumToStr(k * Ts, 3) + ";" + NumToStr(ff, 2) + ";" + NumToStr(u{1}, 4);
    Write log, line + ";" + NumToStr(zc, 4);
  ENDTRAP
ENDMODULE
"""


def main(n: int = 20000) -> float:
    from fswgen.reference.rapid import Hooks, VirtualController, load_program

    t0 = time.perf_counter()
    prog = load_program(BENCH_MOD.replace("NTRAPS", str(n)), "bench.mod")
    t_load = time.perf_counter() - t0
    trap_lines = BENCH_MOD.split("TRAP ctl")[1].split("ENDTRAP")[0]
    n_stmts = sum(1 for ln in trap_lines.splitlines()
                  if ln.strip() and not ln.strip().startswith(("ELSE", "ENDIF")))
    with tempfile.TemporaryDirectory() as d:
        hooks = Hooks(analog_input=lambda name, t: 405.0 + (t % 1.0))
        vc = VirtualController(prog, files_dir=Path(d), signals={"ai_force": "ai"}, hooks=hooks,
                               max_time_s=n * 0.1 + 10.0)
        t0 = time.perf_counter()
        res = vc.run()
        dt = time.perf_counter() - t0
        lines = res.files["bench.csv"].count("\n")
    rate = res.traps_run["ctl"] / dt
    print(f"load+compile {t_load * 1e3:.1f} ms; trap of ~{n_stmts} statements; "
          f"{res.traps_run['ctl']} traps in {dt:.3f} s = {rate:,.0f} traps/s; "
          f"{lines} log lines; {res.statements / res.traps_run['ctl']:.1f} counted stmts/trap")
    return rate


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 20000)
