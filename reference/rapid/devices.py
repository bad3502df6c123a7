"""The file device: a folder, and nothing is read or written outside it (DESIGN.md, "Files").

A file name is split into components that cannot leave the folder (``sandboxed_parts``); every
folder below the root is opened relative to its parent's descriptor without following links
(``open_fd_under``), and only a regular file with a single name is read or written
(``check_regular``). A program writes only files it created in the same run, created exclusively
(``open_under``), and the folder itself may not hold a project, a git repository or fswgen
(``check_files_folder``). POSIX only (O_NOFOLLOW, O_EXCL, dir_fd).
"""
from __future__ import annotations

import errno as errno_
import io
import os
import pathlib
import stat

from ..input_error import InputError
from .errors import run_error

#: entries looked at below a files folder before the run (check_files_folder)
MAX_FOLDER_ENTRIES = 10_000


class FilesFolderError(InputError):
    """A files folder a RAPID program may not write into; str() is one line naming it and why."""


def _fswgen_code() -> tuple:
    """(root, code folders) of fswgen itself: a checkout (editable install: the folder of its
    pyproject.toml, whose generator/, reference/ and templates/ are the code) or the installed
    package (all of it code)."""
    root = pathlib.Path(__file__).resolve().parents[2]
    if (root / "pyproject.toml").is_file():
        return root, tuple(root / n for n in ("generator", "reference", "templates"))
    return root, (root,)


def _is_project_root(d: pathlib.Path) -> str:
    """Why d is a project root or a repository ("" when it is neither)."""
    if (d / ".git").exists() or d.name == ".git":
        return "a git repository (.git)"
    if (d / "fswgen.toml").is_file():
        return "an fswgen project (fswgen.toml)"
    pp = d / "pyproject.toml"
    try:
        if pp.is_file() and pp.stat().st_size <= 1 << 20 and "[tool.fswgen" in pp.read_text("latin-1"):
            return "an fswgen project (pyproject.toml [tool.fswgen])"
    except OSError:
        return ""
    return ""


def check_files_folder(folder, max_entries: int = MAX_FOLDER_ENTRIES) -> None:
    """FilesFolderError unless ``folder`` may stand for a program's file device: it is not, is
    not inside and does not contain a git repository, an fswgen project root or fswgen's own code
    (its checkout or installed package). A folder that does not exist yet is checked where it
    would be made. At most ``max_entries`` entries below it are looked at (links not followed):
    a larger folder is refused, so the check is bounded."""
    given = pathlib.Path(folder)
    d = given.resolve()
    root, code = _fswgen_code()

    def refuse(why):
        return FilesFolderError(f"{given}: --files: {why}; give the program a folder of its own (a new, empty one)")

    if d == root or d in root.parents:
        raise refuse(f"is or contains fswgen's own code ({root})")
    if any(d == c or c in d.parents for c in code):
        raise refuse(f"is inside fswgen's own code ({root})")
    if any(a.name == ".git" for a in (d, *d.parents)):
        raise refuse("is inside a git repository's .git")
    if not d.exists():
        return
    if not d.is_dir():
        raise refuse("cannot use as a folder: it is not a folder")
    why = _is_project_root(d)
    if why:
        raise refuse(f"is {why}")
    stack, seen = [d], 0
    while stack:
        try:
            with os.scandir(stack.pop()) as it:
                for e in it:
                    seen += 1
                    if seen > max_entries:
                        raise refuse(f"has more than {max_entries} entries below it")
                    if e.is_dir(follow_symlinks=False):
                        sub = pathlib.Path(e.path)
                        why = _is_project_root(sub)
                        if why:
                            raise refuse(f"contains {why}: {sub.relative_to(d)}")
                        stack.append(sub)
        except OSError:
            continue


def sandboxed_parts(name: str) -> list:
    """The components of a file name under the file device's root; ERR_FILEOPEN for a name
    that could leave it (absolute, ``..``) or that no file system accepts (NUL, empty)."""
    if not name:
        raise run_error("ERR_FILEOPEN", "empty file name")
    if name.startswith("/"):
        raise run_error("ERR_FILEOPEN", f"absolute file name {name!r}: files stay under the file device's folder")
    if "\0" in name:
        raise run_error("ERR_FILEOPEN", f"file name {name!r} contains a NUL character")
    parts = [c for c in name.split("/") if c not in ("", ".")]
    if ".." in parts:
        raise run_error("ERR_FILEOPEN", f"file name {name!r} has a '..' component: files stay under the"
                                        f" file device's folder")
    if not parts:
        raise run_error("ERR_FILEOPEN", f"bad file name {name!r}")
    return parts


#: files a program may not create even in its own folder: what makes a folder a project or
#: configures a tool that runs there (git, pre-commit, direnv read dot files)
PROJECT_FILES = {"fswgen.toml", "pyproject.toml", "setup.py", "setup.cfg", "conftest.py", "makefile"}


def refuse_special_name(parts: list, name: str) -> None:
    """ERR_FILEOPEN for a new file that is hidden (a component beginning with '.', as .git,
    .envrc, .pre-commit-config.yaml) or a project file (PROJECT_FILES, any case)."""
    if any(p.startswith(".") for p in parts) or parts[-1].lower() in PROJECT_FILES:
        raise run_error("ERR_FILEOPEN", f"cannot create {name!r}: a program creates no hidden file and no"
                                        f" project file ({parts[-1]!r})")


_DIR_FLAGS = os.O_RDONLY | getattr(os, "O_DIRECTORY", 0) | getattr(os, "O_CLOEXEC", 0)
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)


def open_fd_under(root: pathlib.Path, parts: list, flags: int, name: str) -> int:
    """A descriptor of root/parts... opened with ``flags`` without following any symbolic link
    below root: each folder is opened relative to its parent's descriptor with O_NOFOLLOW, so a
    link created between a check and the open cannot redirect it. The root itself is the user's
    choice and may be a link."""
    def refuse(why):
        return run_error("ERR_FILEOPEN", f"cannot open {name!r}: {why}")

    def why(e: OSError, comp: str) -> str:
        if e.errno in (errno_.ELOOP, errno_.EMLINK) or (e.errno == errno_.ENOTDIR and _is_link(dfd, comp)):
            return f"{comp!r} is a symbolic link (links under the files folder are refused)"
        if e.errno == errno_.EEXIST:
            if _is_link(dfd, comp):
                return f"{comp!r} is a symbolic link (links under the files folder are refused)"
            return ("the file exists and this run did not create it (a program writes only the files it"
                    " creates; remove it or use a fresh folder)")
        return e.strerror or str(e)

    try:
        dfd = os.open(root, _DIR_FLAGS)
    except OSError as e:
        raise refuse(f"the files folder: {e.strerror}") from None
    try:
        for comp in parts[:-1]:
            try:
                nfd = os.open(comp, _DIR_FLAGS | _NOFOLLOW, dir_fd=dfd)
            except OSError as e:
                raise refuse(why(e, comp)) from None
            os.close(dfd)
            dfd = nfd
        try:
            return os.open(parts[-1], flags | _NOFOLLOW, 0o666, dir_fd=dfd)
        except OSError as e:
            raise refuse(why(e, parts[-1])) from None
    finally:
        os.close(dfd)


def check_regular(fd: int, name: str):
    """ERR_FILEOPEN unless fd is a regular file with one name (no FIFO, device, hard link)."""
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        raise run_error("ERR_FILEOPEN", f"cannot open {name!r}: not a regular file")
    if st.st_nlink > 1:
        raise run_error("ERR_FILEOPEN", f"cannot open {name!r}: the file has another name (a hard link)")


def open_under(root: pathlib.Path, parts: list, append: bool, name: str, known=None):
    """Open root/parts... for writing through open_fd_under: (file, (st_dev, st_ino)). A new file
    is created exclusively (O_EXCL): an existing file, or a link in its place, is never written.
    ``known``: the (st_dev, st_ino) of the file this run created under that name, opened again
    (never created) and refused if another file has taken its place. Only a regular file with
    one name (no hard link) is written."""
    flags = (os.O_RDWR | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0) | (os.O_APPEND if append else 0)
             | (os.O_CREAT | os.O_EXCL if known is None else 0))
    fd = open_fd_under(root, parts, flags, name)
    try:
        check_regular(fd, name)
        st = os.fstat(fd)
        ident = (st.st_dev, st.st_ino)
        if known is not None and ident != known:
            raise run_error("ERR_FILEOPEN", f"cannot open {name!r}: it is not the file this run created")
        if not append:
            os.ftruncate(fd, 0)
        return io.open(fd, "a+" if append else "w+", encoding="latin-1", newline=""), ident
    except BaseException:
        os.close(fd)
        raise


def _is_link(dfd: int, comp: str) -> bool:
    try:
        return stat.S_ISLNK(os.lstat(comp, dir_fd=dfd).st_mode)
    except OSError:
        return False
