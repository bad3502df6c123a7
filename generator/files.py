"""Atomic file writes: a failed write leaves an existing file untouched."""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path


def write_atomic(path: Path, text: str | bytes) -> None:
    """Write to a temporary file beside ``path``, then rename it over ``path``."""
    path = Path(path)
    data = text.encode("utf-8") if isinstance(text, str) else text
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        # mkstemp makes the file private (0600); give it the mode a plain open() would
        os.chmod(tmp, _mode_of(path))
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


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


class InputFileError(ValueError):
    """An input path that cannot be read as a text file; str() is the reason, without the path."""


def read_input_bytes(path: Path | str, max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of a regular file of at most ``max_bytes``; InputFileError otherwise."""
    path = Path(path)
    try:
        # O_NONBLOCK: opening a FIFO for reading must not wait for a writer
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise InputFileError("cannot read: no such file") from None
    except IsADirectoryError:
        raise InputFileError("cannot read: a directory, not a file") from None
    except OSError as exc:
        raise InputFileError(f"cannot read: {exc.strerror or exc}") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise InputFileError("cannot read: a directory, not a file")
        if not stat.S_ISREG(st.st_mode):
            raise InputFileError("cannot read: not a regular file")
        if st.st_size > max_bytes:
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


def read_input_text(path: Path | str, max_bytes: int = MAX_INPUT_BYTES, encoding: str = "utf-8") -> str:
    """A regular text file, decoded; a UTF-8 byte-order mark (an editor's) is dropped."""
    data = read_input_bytes(path, max_bytes)
    if encoding.replace("-", "").lower() == "utf8" and data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as exc:
        raise InputFileError(f"cannot read: not {encoding} text (byte {exc.start})") from None
