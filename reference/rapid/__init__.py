"""RAPID (ABB robot language) parser and interpreter with a simulated controller.

    prog = load_program(text, "file.mod", target="irc5")      # parse + checks + compile
    vc = VirtualController(prog, files_dir=..., signals={"ai_force": "ai"}, hooks=Hooks(...))
    result = vc.run()                                          # RunResult

The interpreter knows nothing about any particular application: it executes RAPID and calls
hooks for inputs, outputs, path corrections and traps.
"""
from __future__ import annotations

import errno
import os
import pathlib
import stat
from typing import Optional

from .ast import Module
from .compiler import Program, compile_module
from .controller import Hooks, RunResult, VirtualController
from .errors import (ERRNUM, RapidError, RapidRuntimeError, RapidSemanticError, RapidSyntaxError,
                     UnsupportedConstruct)
from .parser import parse_module

__all__ = ["parse_module", "load_program", "run_file", "VirtualController", "RunResult", "Hooks",
           "Program", "Module", "RapidError", "RapidSyntaxError", "RapidSemanticError",
           "UnsupportedConstruct", "RapidRuntimeError", "ERRNUM"]


def load_program(text: str, filename: str = "<rapid>", target: str = "irc5", *,
                 strict_precedence: bool = True, short_circuit: bool = False,
                 count_statements: bool = True) -> Program:
    """Parse, check and compile one RAPID module.

    strict_precedence: reject expressions whose meaning depends on the unverified relative
    priority of NOT / XOR / OR (a NOT operand followed by a binary operator, ``a OR b XOR c``).
    short_circuit: evaluate AND/OR lazily (default: both operands, unverified for RAPID).
    count_statements: keep the statement counter of the trap cost model and busy-loop guard.
    """
    mod = parse_module(text, filename, strict_precedence=strict_precedence)
    return compile_module(mod, filename, target, short_circuit=short_circuit,
                          count_statements=count_statements)


def run_file(path, files_dir=None, signals: Optional[dict] = None, hooks: Optional[Hooks] = None,
             target: str = "irc5", **vc_settings) -> RunResult:
    """Load the module in ``path`` and run its ``main``."""
    path = pathlib.Path(path)
    prog = load_program(read_module_text(path), str(path), target)
    return VirtualController(prog, files_dir=files_dir, signals=signals or {}, hooks=hooks,
                             **vc_settings).run()


MAX_MODULE_BYTES = 16 * 1024 * 1024


def read_module_text(path, max_bytes: int = MAX_MODULE_BYTES) -> str:
    """The text of a module file; OSError for anything but a regular file of at most max_bytes
    (a FIFO is not waited on, /dev/zero is not read)."""
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise OSError(errno.EINVAL, "not a regular file", str(path))
        data = f.read(max_bytes + 1)
        if len(data) > max_bytes:
            raise OSError(errno.EFBIG, f"larger than {max_bytes} bytes", str(path))
    return data.decode("latin-1")
