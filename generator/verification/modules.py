"""Loading RAPID modules from files for a run in the interpreter (`fswgen run`, `fswgen verify`)."""

from __future__ import annotations

from pathlib import Path

from fswgen.reference.input_error import InputError


class ModuleInputError(InputError):
    """Exit 2: a module that does not load, or bad input for a run; str() is one line."""


def read_modules(paths) -> list:
    """[(text, file name)] of the module files; ModuleInputError naming the first that cannot be read."""
    from fswgen.files import InputFileError, read_input_text

    if isinstance(paths, (str, Path)):
        paths = [paths]
    texts = []
    for path in paths:
        try:  # a regular file of bounded size: a FIFO or /dev/zero is refused at once
            texts.append((read_input_text(path, encoding="latin-1"), str(path)))
        except InputFileError as exc:
            raise ModuleInputError(f"{path}: {exc}") from None
    return texts


def load_modules(paths, target: str):
    """The program of these module files (one task) for the target; ModuleInputError naming the file."""
    from fswgen.reference.rapid import RapidSyntaxError, load_program

    texts = read_modules(paths)
    try:
        return load_program(texts, target=target)
    except RapidSyntaxError as exc:
        raise ModuleInputError(str(exc)) from None
