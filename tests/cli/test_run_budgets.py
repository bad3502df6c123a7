"""A run ends within its budgets whatever the program does: real time (socket waits included),
kept records, the task's data, and the size of what is loaded, each with one line, never a
traceback (reference/rapid/DESIGN.md, "Bounds"). Budgets are tiny here: the work is bounded by
the code, never asserted by a timer."""

from __future__ import annotations

import re
import socket

import pytest

from cli_run import fswgen
from fswgen.reference.rapid import RapidRuntimeError, RapidSyntaxError, VirtualController, load_program


def one_line(res) -> str:
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    return lines[0]


ACCEPT_FOREVER = """MODULE Wait
  VAR socketdev s;
  VAR socketdev c;
  PROC main()
    SocketCreate s;
    SocketBind s, "127.0.0.1", {port};
    SocketListen s;
    SocketAccept s, c \\Time:=WAIT_MAX;
  ERROR
    IF ERRNO = ERR_SOCK_TIMEOUT RETRY;
  ENDPROC
ENDMODULE
"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_socket_wait_in_a_retry_loop_ends_at_the_wall_clock_budget(tmp_path):
    port = free_port()
    (tmp_path / "w.mod").write_text(ACCEPT_FOREVER.format(port=port))
    res = fswgen("run", "w.mod", "--allow-socket", f"127.0.0.1:{port}", "--max-wall-s", "0.3",
                 cwd=tmp_path, timeout=60)
    assert res.returncode == 1
    line = one_line(res)
    assert "w.mod:8: ERR_BUDGET: the run took more than 0.3 s of real time (max_wall_s" in line, line


@pytest.mark.parametrize("body", [
    "WHILE TRUE DO\n      x := x + 1;\n    ENDWHILE",            # never waits, busy guard far away
    "WHILE TRUE DO\n      WaitTime 0.001;\n    ENDWHILE",        # waits for ever in simulated time
    "FOR i FROM 1 TO 1E30 DO\n      x := x + 1;\n    ENDFOR",      # bounded, but not in a lifetime
])
def test_a_run_that_never_ends_stops_at_the_wall_clock_budget(body):
    src = f"MODULE L\n  VAR num x;\n  PROC main()\n    {body}\n  ENDPROC\nENDMODULE\n"
    vc = VirtualController(load_program(src, "l.mod"), max_wall_s=0.2, max_time_s=1e9,
                           max_statements_without_wait=10**15)
    with pytest.raises(RapidRuntimeError, match="ERR_BUDGET: the run took more than 0.2 s of real time"):
        vc.run()


RECURSION = """MODULE Rec
  PROC deep(num n)
    VAR string s{10000};
    s{1} := "level " + NumToStr(n, 0);
    deep n + 1;
  ENDPROC
  PROC main()
    deep 1;
  ENDPROC
ENDMODULE
"""


def test_the_local_data_of_active_calls_are_bounded():
    vc = VirtualController(load_program(RECURSION, "rec.mod"), max_live_locals=50_000)
    with pytest.raises(RapidRuntimeError, match="rec.mod:2: ERR_BUDGET: the local data of the routines active at"
                                                " once would hold more than 50000 values"):
        vc.run()


def test_local_data_are_given_back_when_a_call_returns():
    src = RECURSION.replace("    deep n + 1;\n", "    IF n < 3 deep n + 1;\n").replace(
        "    deep 1;\n", "    FOR k FROM 1 TO 50 DO\n      deep 1;\n    ENDFOR\n    TPWrite \"done\";\n")
    vc = VirtualController(load_program(src, "rec.mod"), max_live_locals=30_000)
    assert vc.run().tp_lines == ["done"] and vc.live_locals == 0


def test_max_wall_s_must_be_a_time(tmp_path):
    (tmp_path / "m.mod").write_text("MODULE M\n  PROC main()\n  ENDPROC\nENDMODULE\n")
    res = fswgen("run", "m.mod", "--max-wall-s", "0", cwd=tmp_path)
    assert res.returncode == 2 and "--max-wall-s 0.0: expected a time > 0 s" in one_line(res)


def test_kept_records_are_bounded():
    src = ('MODULE P\n  PROC main()\n    WHILE TRUE DO\n      TPWrite "x";\n      WaitTime 0.01;\n'
           '    ENDWHILE\n  ENDPROC\nENDMODULE\n')
    vc = VirtualController(load_program(src, "p.mod"), max_records=100, max_time_s=1e9)
    with pytest.raises(RapidRuntimeError, match="p.mod:4: ERR_BUDGET: the run keeps more than 100"):
        vc.run()
    assert len(vc.tp_lines) == 100


def many_modules(tmp_path, n: int) -> list:
    names = []
    for i in range(n):
        (tmp_path / f"m{i}.mod").write_text(f"MODULE M{i}\n  VAR string s{i}{{1000000}};\nENDMODULE\n")
        names.append(f"m{i}.mod")
    return names


@pytest.mark.parametrize("command", ["run", "check"])
def test_the_module_data_of_the_whole_task_are_bounded(tmp_path, command):
    """Each module within its own bound, 25 together far beyond: one line, exit 2, no MemoryError."""
    res = fswgen(command, *many_modules(tmp_path, 25), cwd=tmp_path, timeout=120)
    assert res.returncode == 2, res.stderr
    text = res.stdout + res.stderr
    assert "m1.mod:2:14: semantic error: 's1' holds 1000000 values: the module data of the task's modules together" \
        " may hold at most 1000000 values" in text, text
    assert "Traceback" not in text


def test_a_huge_module_is_refused_before_parsing(tmp_path):
    body = "    x := x + 1;\n" * 300_000          # 4.8 MB
    (tmp_path / "big.mod").write_text(f"MODULE Big\n  VAR num x;\n  PROC main()\n{body}  ENDPROC\nENDMODULE\n")
    for command in ("check", "run"):
        res = fswgen(command, "big.mod", cwd=tmp_path, timeout=60)
        assert res.returncode == 2
        text = res.stdout + res.stderr
        assert "big.mod:1:1: too large: the task's modules hold more than 1048576 characters" in text, text
        assert "Traceback" not in text


@pytest.mark.parametrize("body, what", [
    ("    Incr x;\n" * 10_001, "10000 statements (max_statements)"),
    ("    x := [" + ",".join(["1"] * 30_000) + "];\n", "50000 tokens (max_tokens)"),
])
def test_statements_and_tokens_are_counted_before_parsing(body, what):
    src = f"MODULE Big\n  VAR num x;\n  PROC main()\n{body}  ENDPROC\nENDMODULE\n"
    with pytest.raises(RapidSyntaxError, match=re.escape(f"too large: the task's modules hold more than {what}")):
        load_program(src, "big.mod")


def test_the_caps_count_the_modules_of_a_task_together():
    body = "    Incr x;\n" * 6000
    mods = [(f"MODULE M{i}\n  VAR num x;\n  PROC p{i}()\n{body}  ENDPROC\nENDMODULE\n", f"m{i}.mod") for i in (1, 2)]
    with pytest.raises(RapidSyntaxError, match=r"m2.mod:\d+:1: too large: .* 10000 statements"):
        load_program(mods)


def test_a_generated_module_is_well_within_the_caps():
    from checkout import RAPID_OUT
    from fswgen.reference.rapid import check_source_size
    from fswgen.reference.rapid.parser import MAX_STATEMENTS, MAX_TOKENS

    texts = [(p.read_text(encoding="latin-1"), p.name) for p in sorted(RAPID_OUT.glob("*.mod"))]
    check_source_size(texts, max_tokens=MAX_TOKENS, max_statements=MAX_STATEMENTS)


def test_a_huge_constant_for_loop_is_not_unrolled_at_load_time():
    """Loading once counted the loop's values up to the float32 limit (16.7 million) to decide."""
    src = ("MODULE F\n  VAR num x;\n  PROC main()\n    FOR i FROM 1 TO 1E30 DO\n      x := x + 1;\n    ENDFOR\n"
           "  ENDPROC\nENDMODULE\n")
    prog = load_program(src, "f.mod")
    assert "_forvals(" in prog.source and len(prog.source) < 10_000
