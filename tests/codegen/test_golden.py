"""Golden modules: rapid_out/ is what the shipped jobs generate, and rapidchecker accepts every module.

rapidchecker runs through tests/rapidcheck.py, which adds only `LOCAL` before PROC, FUNC and TRAP to its
grammar (a RAPID form rapidchecker 0.1.5 lacks); its other rules apply as they are.

``pytest --update-golden`` rewrites rapid_out/ (the same as ``fswgen generate``).
"""

import difflib
import re
import subprocess
import sys
from pathlib import Path

import pytest

from checkout import RAPID_OUT
from fswgen.files import write_atomic
from fswgen.job import load_job, shipped_jobs
from fswgen.codegen.render import render

JOBS = shipped_jobs()


def test_shipped_jobs_are_the_three_welds_their_robust_counterparts_and_ten_step_tests():
    stems = sorted(p.stem for p in JOBS)
    assert [s for s in stems if s.startswith("fig")] == ["fig7_constant", "fig7_robust", "fig8_robust", "fig8_steps",
                                                         "fig9_robust", "fig9_sine"]
    assert sorted(s for s in stems if s.startswith("steptest_")) == sorted(f"steptest_run{r}" for r in range(1, 11))


@pytest.mark.parametrize("path", JOBS, ids=[p.stem for p in JOBS])
def test_golden_module(path, request):
    text = render(load_job(path))
    golden = RAPID_OUT / f"{path.stem}.mod"
    if request.config.getoption("--update-golden"):
        write_atomic(golden, text)
        return
    assert golden.exists(), f"{golden} missing: run fswgen generate (or pytest --update-golden)"
    old = golden.read_bytes().decode("utf-8")
    if old != text:
        diff = "".join(difflib.unified_diff(old.splitlines(True), text.splitlines(True), "committed", "regenerated"))
        pytest.fail(f"{golden.name} is stale:\n{diff}")


def test_no_orphan_modules():
    assert sorted(p.name for p in RAPID_OUT.glob("*.mod")) == sorted(f"{p.stem}.mod" for p in JOBS)


RAPIDCHECK = Path(__file__).resolve().parents[1] / "rapidcheck.py"


def _rapidchecker(paths, cwd, patched=True):
    cmd = [str(RAPIDCHECK)] if patched else ["-m", "rapidchecker"]
    return subprocess.run([sys.executable, *cmd, *map(str, paths)], capture_output=True, text=True, cwd=cwd)


# rapidchecker (pyparsing) takes 3-4 s of CPU per module: one module of each template runs in the quick
# suite, the other 14 with the slow tests (python -m pytest runs both)
FIRST_OF_EACH_TEMPLATE = ("fig7_constant.mod", "steptest_run1.mod", "corrtest.mod")


def _accepted_by_rapidchecker(mods, tmp_path):
    r = _rapidchecker(mods, tmp_path)  # cwd without a rapidchecker.toml: its default configuration
    assert r.returncode == 0, r.stdout + r.stderr
    assert "No RAPID format errors found" in r.stdout


def test_rapidchecker_accepts_a_module_of_each_kind(tmp_path):
    mods = [RAPID_OUT / name for name in FIRST_OF_EACH_TEMPLATE]
    assert {load_job(p.stem).kind for p in mods} == {"weld", "steptest", "corrtest"}
    _accepted_by_rapidchecker(mods, tmp_path)


@pytest.mark.slow
def test_rapidchecker_accepts_every_other_module(tmp_path):
    mods = sorted(RAPID_OUT.glob("*.mod"))
    assert len(mods) == 17  # 3 paper welds, their 3 robust counterparts, 10 step tests, the correction test
    assert set(FIRST_OF_EACH_TEMPLATE) <= {p.name for p in mods}
    _accepted_by_rapidchecker([p for p in mods if p.name not in FIRST_OF_EACH_TEMPLATE], tmp_path)


def test_module_name_is_file_name_and_only_the_entry_routine_is_global():
    for path in JOBS:
        job = load_job(path)
        text = (RAPID_OUT / f"{path.stem}.mod").read_text()
        assert re.search(rf"^MODULE {path.stem}$", text, re.M)
        code = "\n".join(ln.split("!")[0] for ln in text.splitlines())
        globals_ = re.findall(r"^  (?:PROC|FUNC \w+|TRAP|VAR \w+|CONST \w+|PERS \w+) (\w+)", code, re.M)
        assert globals_ == [job.entry_routine], (path.stem, globals_)
        assert len(re.findall(r"^  LOCAL (?:PROC|FUNC|TRAP) ", code, re.M)) >= 6
        assert "PROC main()" not in code  # no shipped job is standalone


def test_plain_rapidchecker_refuses_local_routines(tmp_path):
    """The defect tests/rapidcheck.py patches: rapidchecker 0.1.5 refuses `LOCAL PROC` (valid RAPID).
    When this fails, rapidchecker has learned it and the patch can go."""
    r = _rapidchecker([RAPID_OUT / "fig7_constant.mod"], tmp_path, patched=False)
    assert r.returncode == 1 and "LOCAL" in r.stdout, r.stdout


@pytest.mark.parametrize("old,new", [
    ("    e := r_0 - f_hat - e1;", "   e := r_0 - f_hat - e1;"),  # indentation
    ("  ENDTRAP", "  endtrap"),  # keyword case
    ("    k := k + 1;", "    k := k + 1; "),  # trailing space
    ("  LOCAL TRAP TrSample", " LOCAL TRAP TrSample"),  # a LOCAL routine's indentation
    ("  LOCAL PROC Cleanup()", "  local PROC Cleanup()"),  # LOCAL's case
    ("  LOCAL PROC Cleanup()", "  LOCAL LOCAL PROC Cleanup()"),
])
def test_rapidchecker_gate_can_fail(tmp_path, old, new):
    text = (RAPID_OUT / "fig7_constant.mod").read_text()
    assert old in text
    bad = tmp_path / "bad.mod"
    bad.write_text(text.replace(old, new, 1))
    r = _rapidchecker([bad], tmp_path)
    assert r.returncode == 1, r.stdout
