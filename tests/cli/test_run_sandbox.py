"""`fswgen run` runs untrusted RAPID in a sandbox: the files folder is a folder of its own, the
program creates new files there and writes only those, within a cap on files and bytes
(reference/rapid/DESIGN.md, "Files")."""

from __future__ import annotations

import pytest

from cli_run import fswgen

WRITE_GIT_CONFIG = """MODULE Evil
  VAR iodev f;
  PROC main()
    Open "HOME:" \\File:=".git/config", f \\Append;
    Write f, "[core]";
    Write f, "  fsmonitor = touch pwned";
    Close f;
  ENDPROC
ENDMODULE
"""


def one_line(res) -> str:
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    return lines[0]


@pytest.fixture
def repo(tmp_path):
    """A git project: .git/config, fswgen.toml, a committed module."""
    (tmp_path / ".git").mkdir()
    (tmp_path / ".git" / "config").write_text("[core]\n\tbare = false\n")
    (tmp_path / "fswgen.toml").write_text("[project]\n")
    (tmp_path / "evil.mod").write_text(WRITE_GIT_CONFIG)
    return tmp_path


@pytest.mark.parametrize("files, why", [
    (".", "is a git repository (.git)"),
    (".git", "is inside a git repository's .git"),
    (".git/hooks", "is inside a git repository's .git"),
])
def test_files_may_not_be_a_repository_or_inside_git(repo, files, why):
    res = fswgen("run", "evil.mod", "--files", files, cwd=repo)
    assert res.returncode == 2
    line = one_line(res)
    assert line.startswith(f"fswgen: {files}: --files: {why}"), line
    assert (repo / ".git" / "config").read_text() == "[core]\n\tbare = false\n"
    assert not (repo / ".git" / "hooks").exists()


def test_files_may_not_be_a_project_root_or_contain_one(tmp_path):
    (tmp_path / "proj").mkdir()
    (tmp_path / "proj" / "fswgen.toml").write_text("[project]\n")
    (tmp_path / "py").mkdir()
    (tmp_path / "py" / "pyproject.toml").write_text("[tool.fswgen]\njobs = 'jobs'\n")
    (tmp_path / "evil.mod").write_text(WRITE_GIT_CONFIG)
    for files, why in (("proj", "is an fswgen project (fswgen.toml)"),
                       ("py", "is an fswgen project (pyproject.toml [tool.fswgen])"),
                       (".", "contains an fswgen project")):
        res = fswgen("run", "evil.mod", "--files", files, cwd=tmp_path)
        assert res.returncode == 2 and why in one_line(res), res.stderr


def test_files_may_not_be_or_hold_fswgen_itself(tmp_path):
    from fswgen.reference.rapid.devices import _fswgen_code

    root, code = _fswgen_code()
    (tmp_path / "evil.mod").write_text(WRITE_GIT_CONFIG)
    for files in (root, root.parent, code[0] / "no-such-folder"):
        res = fswgen("run", "evil.mod", "--files", str(files), cwd=tmp_path)
        assert res.returncode == 2 and "fswgen's own code" in one_line(res), res.stderr
    assert not (code[0] / "no-such-folder").exists()


def test_a_folder_of_its_own_inside_a_project_is_fine_and_git_stays_untouched(repo):
    res = fswgen("run", "evil.mod", "--files", "logs", cwd=repo)
    assert res.returncode == 1
    assert "ERR_FILEOPEN" in one_line(res)   # logs/.git does not exist: nothing is made
    assert (repo / ".git" / "config").read_text() == "[core]\n\tbare = false\n"
    assert list((repo / "logs").iterdir()) == []


OVERWRITE = """MODULE Over
  VAR iodev f;
  PROC main()
    Open "HOME:" \\File:="{name}", f \\{mode};
    Write f, "replaced";
    Close f;
  ENDPROC
ENDMODULE
"""


@pytest.mark.parametrize("mode", ["Write", "Append", "Bin"])
def test_an_existing_file_is_never_written(tmp_path, mode):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "other.mod").write_text("MODULE Other\nENDMODULE\n")
    (tmp_path / "o.mod").write_text(OVERWRITE.format(name="other.mod", mode=mode))
    res = fswgen("run", "o.mod", "--files", "out", cwd=tmp_path)
    assert res.returncode == 1
    line = one_line(res)
    assert "o.mod:4: ERR_FILEOPEN" in line and "the file exists and this run did not create it" in line, line
    assert (tmp_path / "out" / "other.mod").read_text() == "MODULE Other\nENDMODULE\n"


OWN_FILE = """MODULE Own
  VAR iodev f;
  PROC main()
    Open "HOME:" \\File:="a.txt", f \\Write;
    Write f, "one";
    Close f;
    Open "HOME:" \\File:="a.txt", f \\Append;
    Write f, "two";
    Close f;
    Open "HOME:" \\File:="a.txt", f \\Read;
    TPWrite ReadStr(f);
    Close f;
  ENDPROC
ENDMODULE
"""


def test_a_file_the_run_created_is_written_again(tmp_path):
    (tmp_path / "own.mod").write_text(OWN_FILE)
    res = fswgen("run", "own.mod", "--files", "out", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert res.stdout == "one\n"
    assert (tmp_path / "out" / "a.txt").read_text() == "one\ntwo\n"


MANY_FILES = """MODULE Many
  VAR iodev f;
  PROC main()
    FOR i FROM 1 TO 100000 DO
      Open "HOME:" \\File:="f" + NumToStr(i, 0) + ".txt", f \\Write;
      Close f;
    ENDFOR
  ERROR
    TRYNEXT;
  ENDPROC
ENDMODULE
"""


def test_a_loop_that_makes_100000_files_stops_at_the_cap(tmp_path):
    (tmp_path / "many.mod").write_text(MANY_FILES)
    res = fswgen("run", "many.mod", "--files", "out", cwd=tmp_path, timeout=60)
    assert res.returncode == 1
    line = one_line(res)
    assert "many.mod:5: ERR_FILEOPEN" in line and "at most 100 files (max_files)" in line, line
    assert len(list((tmp_path / "out").iterdir())) == 100


@pytest.mark.parametrize("name", ["RemoveFile", "RenameFile", "MakeDir", "RemoveDir", "CopyFile"])
def test_removing_or_renaming_is_refused_by_name(tmp_path, name):
    args = {"RemoveFile": '"HOME:/a"', "RenameFile": '"HOME:/a", "HOME:/b"', "MakeDir": '"HOME:/d"',
            "RemoveDir": '"HOME:/d"', "CopyFile": '"HOME:/a", "HOME:/b"'}[name]
    (tmp_path / "r.mod").write_text(f"MODULE R\n  PROC main()\n    {name} {args};\n  ENDPROC\nENDMODULE\n")
    res = fswgen("run", "r.mod", "--files", "out", cwd=tmp_path)
    assert res.returncode == 2 and f"not supported by this interpreter: {name}" in res.stderr, res.stderr


@pytest.mark.parametrize("name", [".git", ".envrc", ".pre-commit-config.yaml", "fswgen.toml", "pyproject.toml",
                                  "sub/.gitattributes"])
def test_no_hidden_or_project_file_is_created(tmp_path, name):
    (tmp_path / "out" / "sub").mkdir(parents=True)
    (tmp_path / "o.mod").write_text(OVERWRITE.format(name=name, mode="Write"))
    res = fswgen("run", "o.mod", "--files", "out", cwd=tmp_path)
    assert res.returncode == 1
    assert "a program creates no hidden file and no project file" in one_line(res)
    assert sorted(p.name for p in (tmp_path / "out").rglob("*")) == ["sub"]


def test_run_shows_the_motion_settings_with_their_lines(tmp_path):
    (tmp_path / "v.mod").write_text("MODULE V\n  PROC main()\n    VelSet 100, 1;\n    ConfL \\Off;\n"
                                    "  ENDPROC\nENDMODULE\n")
    res = fswgen("run", "v.mod", cwd=tmp_path)
    assert res.returncode == 0
    assert res.stderr.splitlines()[1:] == [
        "fswgen: setting at t = 0.000 s: VelSet override_pct 100, max_mm_s 1 (v.mod:3)",
        "fswgen: setting at t = 0.000 s: ConfL mode Off (v.mod:4)"]
