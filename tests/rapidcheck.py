"""rapidchecker with `LOCAL` routines and TRAP handlers: ``python tests/rapidcheck.py FILE ...``.

rapidchecker 0.1.5's grammar allows ``LOCAL`` before a data declaration only; RAPID allows it before
``PROC``, ``FUNC`` and ``TRAP`` too (a routine private to its module), and every generated routine
but the entry routine is LOCAL. This patch adds an optional ``LOCAL`` in front of the three routine
definitions, moves the indentation check of the routine keyword to the start of the definition (the
``LOCAL``, when there is one). Its TRAP takes no ``ERROR`` or ``UNDO`` handler, which RAPID's trap routine
declaration has as a procedure's (``TRAP name ... [ERROR ...] [UNDO ...] ENDTRAP``; the generated sampling
TRAP has an ERROR handler): the patch gives it the procedure's two optional sections. It changes nothing
else: every other rule of rapidchecker (its
grammar, keyword case, indentation, whitespace) still applies, run by rapidchecker's own command.
"""

from __future__ import annotations

import sys

import pyparsing as pp


def patch() -> None:
    from rapidchecker.parser import grammar as G
    from rapidchecker.parser import tokens as T
    from rapidchecker.parser.indent import INDENT_CHECKPOINT, check_indent

    if getattr(G, "_fswgen_local_routines", False):
        return
    def is_indent_check(action) -> bool:  # pyparsing wraps each parse action under its name
        return action is check_indent or getattr(action, "__name__", "") == check_indent.__name__

    for keyword in (T.PROC, T.FUNC, T.TRAP):
        kept = [a for a in keyword.parseAction if not is_indent_check(a)]
        if len(kept) != len(keyword.parseAction) - 1:
            raise RuntimeError(f"rapidchecker's grammar changed: no indentation check on {keyword}")
        keyword.parseAction = kept
    # a TRAP's ERROR and UNDO handlers, the procedure's rules
    G.trap_def = (T.TRAP - G.identifier - G.stmt_block - pp.Optional(G.error_section) - pp.Optional(G.undo_section)
                  - INDENT_CHECKPOINT - T.ENDTRAP)
    # the indentation is checked once a routine starts here (ENDMODULE is checked by its own rule)
    starts = pp.FollowedBy(pp.Optional(T.LOCAL) + (T.PROC | T.FUNC | T.TRAP))
    routine = starts + INDENT_CHECKPOINT.copy() + pp.Optional(T.LOCAL) + (G.func_def | G.proc_def | G.trap_def)
    if not isinstance(G.def_section, pp.ZeroOrMore):
        raise RuntimeError("rapidchecker's grammar changed: def_section")
    G.def_section.expr = routine
    G.module.ignore(G.comment)  # the comment rule reaches the new elements too
    G._fswgen_local_routines = True


def main(argv: list[str]) -> None:
    patch()
    from rapidchecker.cli import cli

    cli(argv)


if __name__ == "__main__":
    main(sys.argv[1:])
