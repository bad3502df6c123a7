"""The file device: a folder, and nothing is read or written outside it (DESIGN.md, "Files").

A file name is split into components that cannot leave the folder (``sandboxed_parts``); every
folder below the root is opened relative to its parent's descriptor without following links
(``open_fd_under``), and only a regular file with a single name is read or written
(``check_regular``). POSIX only (O_NOFOLLOW, dir_fd).
"""
from __future__ import annotations

import errno as errno_
import io
import os
import pathlib
import stat

from .errors import run_error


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


def open_under(root: pathlib.Path, parts: list, append: bool, name: str):
    """Open root/parts... for writing through open_fd_under. Only a regular file with one name
    (no hard link) is written."""
    flags = (os.O_RDWR | os.O_CREAT | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)
             | (os.O_APPEND if append else 0))
    fd = open_fd_under(root, parts, flags, name)
    try:
        check_regular(fd, name)
        if not append:
            os.ftruncate(fd, 0)
        return io.open(fd, "a+" if append else "w+", encoding="latin-1", newline="")
    except BaseException:
        os.close(fd)
        raise


def _is_link(dfd: int, comp: str) -> bool:
    try:
        return stat.S_ISLNK(os.lstat(comp, dir_fd=dfd).st_mode)
    except OSError:
        return False
