"""ReferenceRun: what a run of a generated module must log and write, as its kind's reference model computes it.

A kind of module (fswgen.kinds) computes one from the reference model of its controller (a weld: the
tracking controller of eqs. 1-27 through the robot's path correction; a step test: the depth schedule of
section III); verify compares the module's run in the interpreter with it, cell for cell.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

from fswgen.reference.f32 import numtostr
from fswgen.reference.module_contract import FAULT_NONE, LOG_DECIMALS


@dataclass
class ReferenceRun:
    columns: tuple[str, ...]  # the log's columns (module_contract.LOG_COLUMNS of the kind)
    samples: list  # one record a sample, with an attribute per log column
    offsets_mm: list[float]  # every CorrWrite's offset along the correction axis
    forces_kN: list[float]  # the force the reference run read at each sample (a replay feeds them in)
    fault: tuple[int, int] | None  # (fault code, sample) the run stops at; None: it runs to its end
    references_kN: list[float] = field(default_factory=list)  # the force a weld follows (a step test: none)

    @cached_property
    def rows(self) -> list[list[str]]:
        """The log's rows as the module's NumToStr writes them (module_contract.LOG_DECIMALS)."""
        return [[numtostr(getattr(s, c), LOG_DECIMALS[c]) for c in self.columns] for s in self.samples]

    def values(self, column: str) -> list:
        """One column's values, unrounded."""
        return [getattr(s, column) for s in self.samples]

    @property
    def fault_code(self) -> int:
        return FAULT_NONE if self.fault is None else self.fault[0]
