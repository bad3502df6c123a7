"""Bounded file access: outputs written atomically and only onto what they may replace, inputs read bounded.

Outputs. Every file fswgen writes goes through ``write_atomic``: a temporary file
beside the target, then a rename over it, so a failed write leaves the old file
untouched. The target must be missing or a regular file: an existing directory,
device (``/dev/null``), FIFO or socket is refused, and so is a symbolic link
(fswgen neither writes through a link nor replaces it: name the file itself).
The check runs before the temporary file is made. A folder given as an output
(``generate --out``, ``identify --plot``) may be a link to a folder.
"""

from __future__ import annotations

import os
import re
import stat
import tempfile
from pathlib import Path

from fswgen.reference.input_error import InputError

#: write_atomic's temporary files: ``.NAME.XXXXXXXX.tmp`` beside NAME (mkstemp's 8 random characters).
#: A kill -9 during the write leaves one behind; generate removes them and --check fails on them.
TEMP_FILE = re.compile(r"^\.(?P<name>.+)\.[A-Za-z0-9_]{8}\.tmp$")


class OutputPathError(InputError):
    """An output that cannot or must not be written; str() is one line naming the path."""

    def __init__(self, path, reason: str):
        self.path = Path(path)
        super().__init__(f"{path}: cannot write: {reason}")


_NOT_REGULAR = (
    (stat.S_ISDIR, "a directory, not a file"),
    (stat.S_ISCHR, "a character device, not a regular file"),
    (stat.S_ISBLK, "a block device, not a regular file"),
    (stat.S_ISFIFO, "a FIFO (named pipe), not a regular file"),
    (stat.S_ISSOCK, "a socket, not a regular file"),
)


def check_output_file(path: Path | str) -> None:
    """OutputPathError unless ``path`` is missing or a regular file (not a symbolic link); nothing is written."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    except OSError as exc:  # a parent that is a file (ENOTDIR), no permission
        raise OutputPathError(path, exc.strerror or str(exc)) from None
    if stat.S_ISLNK(st.st_mode):
        raise OutputPathError(path, "a symbolic link (fswgen does not write through or replace links;"
                              " name the file itself)")
    for test, what in _NOT_REGULAR:
        if test(st.st_mode):
            raise OutputPathError(path, what)
    if not stat.S_ISREG(st.st_mode):  # pragma: no cover - every POSIX type is listed above
        raise OutputPathError(path, "not a regular file")


def check_output_dir(path: Path | str) -> None:
    """OutputPathError unless ``path`` is missing or a folder (a link to a folder is one)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        if os.path.lexists(path):
            raise OutputPathError(path, "a symbolic link to nothing, not a folder") from None
        return
    except OSError as exc:
        raise OutputPathError(path, exc.strerror or str(exc)) from None
    if not stat.S_ISDIR(st.st_mode):
        raise OutputPathError(path, "not a folder")


def write_atomic(path: Path, text: str | bytes) -> None:
    """Write to a temporary file beside ``path``, then rename it over ``path``.

    OutputPathError (naming ``path``) when the target may not be replaced (check_output_file) or the
    write fails (a full disk, no permission); the existing file is then untouched.
    """
    path = Path(path)
    data = text.encode("utf-8") if isinstance(text, str) else text
    check_output_file(path)  # before the temporary file exists
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputPathError(path, f"its folder {path.parent}: {exc.strerror or exc}") from None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OutputPathError(path, exc.strerror or str(exc)) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        # mkstemp makes the file private (0600); give it the mode a plain open() would
        os.chmod(tmp, _mode_of(path))
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError):
            raise OutputPathError(path, exc.strerror or str(exc)) from None
        raise


def stale_temp_files(folder: Path, suffix: str = "") -> list[Path]:
    """write_atomic's temporary files in ``folder`` (of targets ending in ``suffix``), left by a killed write."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    found = []
    for p in sorted(folder.iterdir()):
        m = TEMP_FILE.match(p.name)
        if m and m["name"].endswith(suffix) and not p.is_symlink() and p.is_file():
            found.append(p)
    return found


def _mode_of(path: Path) -> int:
    """The existing file's mode, else 0666 less the umask."""
    try:
        return path.stat().st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


# Inputs (jobs, model files, logs, RAPID sources) are small text files. A bigger one, or one
# that is not a regular file (a FIFO would block the open, /dev/zero never ends), is refused
# before it is read, so bad input costs bounded time and memory.
MAX_INPUT_BYTES = 64 * 1024 * 1024


class InputFileError(InputError):
    """An input path that cannot be read as a text file; str() is the reason, without the path."""


def _open_regular(path: Path) -> int:
    """A read-only descriptor of a regular file (a FIFO does not block the open); InputFileError otherwise."""
    try:
        # O_NONBLOCK: opening a FIFO for reading must not wait for a writer
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise InputFileError("cannot read: no such file") from None
    except IsADirectoryError:
        raise InputFileError("cannot read: a directory, not a file") from None
    except OSError as exc:
        raise InputFileError(f"cannot read: {exc.strerror or exc}") from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        os.close(fd)
        what = "a directory, not a file" if stat.S_ISDIR(st.st_mode) else "not a regular file"
        raise InputFileError(f"cannot read: {what}")
    return fd


def read_input_bytes(path: Path | str, max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of a regular file of at most ``max_bytes``; InputFileError otherwise."""
    fd = _open_regular(Path(path))
    try:
        if os.fstat(fd).st_size > max_bytes:
            raise InputFileError(f"cannot read: larger than {max_bytes} bytes")
        chunks, total = [], 0
        while True:
            try:
                chunk = os.read(fd, 1 << 20)
            except OSError as exc:
                raise InputFileError(f"cannot read: {exc.strerror or exc}") from None
            if not chunk:
                break
            total += len(chunk)
            if total > max_bytes:  # grew while being read
                raise InputFileError(f"cannot read: larger than {max_bytes} bytes")
            chunks.append(chunk)
        return b"".join(chunks)
    finally:
        os.close(fd)


def read_input_head(path: Path | str, max_bytes: int) -> bytes:
    """The first ``max_bytes`` bytes (or fewer) of a regular file; InputFileError otherwise."""
    fd = _open_regular(Path(path))
    try:
        chunks, total = [], 0
        while total < max_bytes:
            try:
                chunk = os.read(fd, min(1 << 20, max_bytes - total))
            except OSError as exc:
                raise InputFileError(f"cannot read: {exc.strerror or exc}") from None
            if not chunk:
                break
            total += len(chunk)
            chunks.append(chunk)
        return b"".join(chunks)
    finally:
        os.close(fd)


def read_input_text(path: Path | str, max_bytes: int = MAX_INPUT_BYTES, encoding: str = "utf-8") -> str:
    """A regular text file, decoded; a UTF-8 byte-order mark (an editor's) is dropped."""
    data = read_input_bytes(path, max_bytes)
    if encoding.replace("-", "").lower() == "utf8" and data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as exc:
        raise InputFileError(f"cannot read: not {encoding} text (byte {exc.start})") from None
