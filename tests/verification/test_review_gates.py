"""fswgen review gates the pull request, not the other way round: in a project from ``fswgen init``, a commit that
edits the committed module fails whatever the head's gates say; the gates come from the base revision (fswgen.toml
[review] or pyproject.toml [tool.fswgen.review]); the robust gate is on by default."""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
from pathlib import Path

import pytest

from fswgen.cli import main

GIT_ENV = {"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@example.org", "GIT_COMMITTER_NAME": "t",
           "GIT_COMMITTER_EMAIL": "t@example.org", "GIT_AUTHOR_DATE": "2026-01-01T00:00:00Z",
           "GIT_COMMITTER_DATE": "2026-01-01T00:00:00Z"}
cwd = contextlib.chdir


def git(repo: Path, *args: str) -> str:
    env = dict(os.environ, **GIT_ENV)
    return subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True, text=True, env=env).stdout


def commit(repo: Path, message: str) -> None:
    git(repo, "add", "-A")
    git(repo, "commit", "-qm", message)


def review(repo: Path, capsys, *args: str) -> tuple[int, dict]:
    capsys.readouterr()
    with cwd(repo):
        rc = main(["review", "--base", "HEAD~1", "--head", "HEAD", "--json", *args])
    return rc, json.loads(capsys.readouterr().out)


@pytest.fixture
def demo(tmp_path, capsys) -> Path:
    """``fswgen init demo``, generated and committed."""
    with cwd(tmp_path):
        assert main(["init", "demo"]) == 0
    repo = tmp_path / "demo"
    with cwd(repo):
        assert main(["generate"]) == 0
    git(repo, "init", "-q")
    commit(repo, "a new project")
    capsys.readouterr()
    return repo


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert text.count(old) == 1, old
    path.write_text(text.replace(old, new), encoding="utf-8")


def test_an_edited_d_max_fails_the_review_whatever_the_heads_gates_say(demo, capsys):
    edit(demo / "rapid_out" / "weld.mod", "D_MAX := 4.7999997;", "D_MAX := 9.5;")
    (demo / "fswgen.toml").write_text((demo / "fswgen.toml").read_text(encoding="utf-8")
                                      + '\n[review]\nrobust = "off"\nverify = false\nallow_gate_changes = true\n',
                                      encoding="utf-8")
    commit(demo, "a deeper limit, and the gates off")
    rc, rep = review(demo, capsys)
    assert rc == 1 and not rep["pass"]
    (e,) = rep["jobs"]
    assert e["gate_failures"][0].startswith("the committed module rapid_out/weld.mod is not what jobs/weld.toml"
                                            " generates: line "), e["gate_failures"]
    assert "D_MAX := 9.5;" in e["gate_failures"][0]
    assert e["verify"] == "failed"  # verify ran on the committed file (the base's gate verify = true)
    # the change of the gates is named, and fails: the base does not allow it
    assert rep["gates"] == {"robust": "pass", "verify": True, "limits": {}, "max_increase_pct": {},
                            "allow_gate_changes": False}
    assert rep["gates_changed"] == ['robust: "pass" -> "off"', "verify: true -> false",
                                    "allow_gate_changes: false -> true"]
    assert rep["gates_changed_fail"] is True
    capsys.readouterr()
    with cwd(demo):
        assert main(["review", "--base", "HEAD~1", "--head", "HEAD"]) == 1
    out = capsys.readouterr().out
    assert "FAIL the gates change in this range" in out and "FAIL jobs/weld.toml: the committed module" in out


def test_a_design_that_fails_the_robust_check_fails_the_default_review(demo, capsys):
    edit(demo / "jobs" / "weld.toml", 'method = "robust"\n', "")  # the paper's design: unstable on some plants
    with cwd(demo):
        assert main(["generate"]) == 0
    commit(demo, "the paper's design")
    rc, rep = review(demo, capsys)
    assert rc == 1
    (e,) = rep["jobs"]
    assert "robust check now FAILS" in e["gate_failures"] and e["verify"] == "ok"


@pytest.mark.parametrize("where, table", [("fswgen.toml", "[review]"), ("pyproject.toml", "[tool.fswgen.review]")])
def test_the_bases_gates_apply_from_either_file(demo, capsys, where, table):
    """robust = "off" in the base (either file) lets the same robust failure through; the head may not switch it
    back off once the base has it on."""
    path = demo / where
    before = path.read_text(encoding="utf-8") if path.exists() else ""
    path.write_text(before + f'\n{table}\nrobust = "off"\n', encoding="utf-8")
    commit(demo, "no robust gate")
    edit(demo / "jobs" / "weld.toml", 'method = "robust"\n', "")
    with cwd(demo):
        assert main(["generate"]) == 0
    commit(demo, "the paper's design")
    rc, rep = review(demo, capsys)
    assert rc == 0 and rep["gates"]["robust"] == "off" and rep["gates_changed"] == [], rep


def test_a_gate_change_the_base_allows_is_reported_and_passes(demo, capsys):
    fswgen_toml = demo / "fswgen.toml"
    base = fswgen_toml.read_text(encoding="utf-8")
    fswgen_toml.write_text(base + "\n[review]\nallow_gate_changes = true\n", encoding="utf-8")
    commit(demo, "gate changes allowed")
    fswgen_toml.write_text(base + '\n[review]\nallow_gate_changes = true\nrobust = "no-worse"\n', encoding="utf-8")
    edit(demo / "jobs" / "weld.toml", "level_kN = 3.7", "level_kN = 3.6")
    with cwd(demo):
        assert main(["generate"]) == 0
    commit(demo, "a lower force, and robust no-worse")
    rc, rep = review(demo, capsys)
    assert rc == 0 and rep["gates_changed"] == ['robust: "pass" -> "no-worse"'] and not rep["gates_changed_fail"]


def test_a_key_set_differently_in_both_files_is_exit_2(demo, capsys):
    (demo / "fswgen.toml").write_text((demo / "fswgen.toml").read_text(encoding="utf-8")
                                      + '\n[review]\nrobust = "off"\n', encoding="utf-8")
    (demo / "pyproject.toml").write_text('[tool.fswgen.review]\nrobust = "pass"\n', encoding="utf-8")
    commit(demo, "two gate tables")
    edit(demo / "jobs" / "weld.toml", "level_kN = 3.7", "level_kN = 3.6")
    with cwd(demo):
        assert main(["generate"]) == 0
    commit(demo, "a lower force")
    capsys.readouterr()
    with cwd(demo):
        assert main(["review", "--base", "HEAD~1", "--head", "HEAD"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["fswgen: HEAD~1:pyproject.toml: tool.fswgen.review.robust: 'pass' here, 'off' in"
                   " HEAD~1:fswgen.toml: keep the gates in one file"], err
