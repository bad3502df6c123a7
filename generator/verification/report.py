"""What `fswgen verify` found for one module: the stages' results, the float64 comparison, and how it is told.

The report formats its own one-line summary and its JSON object, so that the command only prints them.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Mismatch:
    stage: str
    k: int | None
    signal: str
    module: str
    reference: str

    def line(self) -> str:
        at = f"k={self.k} " if self.k is not None else ""
        return f"{self.stage}: {at}{self.signal}: module {self.module}, reference {self.reference}"


@dataclass
class StageResult:
    """One comparison a stage made. ``case_of``: the summary counts this result among these cases
    ("guard cases") instead of naming it; ``behavioural``: it compares what the module does, not its text."""

    name: str
    samples: int = 0
    mismatches: int = 0
    first: Mismatch | None = None
    proves: str = ""
    case_of: str | None = None
    behavioural: bool = True

    def add(self, m: Mismatch) -> None:
        self.mismatches += 1
        if self.first is None:
            self.first = m

    @property
    def ok(self) -> bool:
        return self.mismatches == 0

    @property
    def label(self) -> str:
        return self.name.replace("_", " ")

    def to_dict(self) -> dict:
        return {"ok": self.ok, "samples": self.samples, "mismatches": self.mismatches,
                "first": None if self.first is None else self.first.__dict__, "proves": self.proves}


@dataclass
class Report:
    module: str
    job: str
    kind: str
    stages: list[StageResult] = field(default_factory=list)
    float64: dict[str, dict] = field(default_factory=dict)
    overruns: int = 0
    max_trap_s: float = 0.0
    notes: list[str] = field(default_factory=list)
    #: the nominal closed-loop run's samples (the summary's count: a stage with slow traps may log more)
    nominal_samples: int | None = None

    @property
    def float64_ok(self) -> bool:
        return all(v["ok"] for v in self.float64.values())

    @property
    def ok(self) -> bool:
        return all(s.ok for s in self.stages) and self.float64_ok

    @property
    def behaviour_ok(self) -> bool:
        """Every comparison of what the module does passes (its text may still differ from the job's)."""
        return all(s.ok for s in self.stages if s.behavioural) and self.float64_ok

    def first_problem(self) -> str | None:
        """The first behavioural difference (what the change does on the robot tells more than where the text
        differs), else the text's."""
        for s in self.stages:
            if s.behavioural and s.first is not None:
                return s.first.line()
        for name, v in self.float64.items():
            if not v["ok"]:
                return (f"float64: k={v['k_max']} {name}: |module - float64 reference| = {v['max_abs_diff']:.3g}"
                        f" > tolerance {v['tolerance']:.3g}")
        return next((s.first.line() for s in self.stages if s.first is not None), None)

    def _stage_words(self, results: list[StageResult]) -> list[str]:
        """The results named one by one, then the counted cases, each group once, in the stages' order."""
        named = [s.label for s in results if s.case_of is None]
        counts: dict[str, int] = {}
        for s in results:
            if s.case_of is not None:
                counts[s.case_of] = counts.get(s.case_of, 0) + 1
        return named + [f"{n} {label}" for label, n in counts.items()]

    def summary(self) -> str:
        """The one line of `fswgen verify` for this module."""
        # "ok" says the text is the job's module; the runs are named, and whatever fails
        named = ", ".join(self._stage_words([s for s in self.stages if s.behavioural]))
        bad = self._stage_words([s for s in self.stages if not s.ok])
        stages = f"{named} bit-exact" if self.ok or not bad else f"DIFFERS in {', '.join(bad)}"
        f64 = ""
        if self.float64:
            f64 = "; float64 " + ("within tolerance" if self.float64_ok else "OUT OF TOLERANCE")
        n = self.nominal_samples if self.nominal_samples is not None else max(
            (s.samples for s in self.stages), default=0)
        return f"{'ok  ' if self.ok else 'FAIL'} {self.module}: {n} samples; {stages}{f64}; {self.overruns} overrun(s)"

    def lines(self) -> list[str]:
        """The summary, the notes and, for a failed module, its first difference."""
        out = [self.summary(), *(f"     note: {note}" for note in self.notes)]
        if not self.ok:
            out.append(f"     first difference: {self.first_problem()}")
        return out

    def to_dict(self) -> dict:
        return {
            "module": self.module, "job": self.job, "kind": self.kind, "ok": self.ok,
            "stages": {s.name: s.to_dict() for s in self.stages}, "float64": self.float64,
            "overruns": self.overruns, "max_trap_duration_s": self.max_trap_s,
            "first_problem": self.first_problem(), "notes": self.notes,
        }
