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
    #: the behavioural stages ran on a file that need not be the job's text (verify --edited); without it a
    #: text that is not the job's module fails before anything runs
    edited: bool = False

    @property
    def text_stage(self) -> StageResult | None:
        return next((s for s in self.stages if not s.behavioural), None)

    @property
    def hand_edited(self) -> bool:
        """The file is not, byte for byte, the module its job generates."""
        t = self.text_stage
        return t is not None and not t.ok

    def text_problem(self) -> str | None:
        """Where the file first differs from the job's module, in words (None: it does not)."""
        t = self.text_stage
        if t is None or t.first is None:
            return None
        m = t.first
        return f"not the module {self.job} generates: {m.signal}: {m.module} (the job's: {m.reference})"

    def passed(self, accept_edited: bool = False) -> bool:
        """The verdict's exit status: the file is proven; or, accepted as hand-edited, it behaves as the job's."""
        return self.ok or (accept_edited and self.edited and self.behaviour_ok)

    @property
    def float64_ok(self) -> bool:
        return all(v["ok"] for v in self.float64.values())

    @property
    def ok(self) -> bool:
        return all(s.ok for s in self.stages) and self.float64_ok

    @property
    def behaviour_ok(self) -> bool:
        """Every comparison of what the module does passes (its text may still differ from the job's); False
        when nothing ran."""
        runs = [s for s in self.stages if s.behavioural]
        return bool(runs) and all(s.ok for s in runs) and self.float64_ok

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
        if self.hand_edited and not self.edited:
            # nothing ran: what would run is not what goes to the robot
            return f"FAIL {self.module}: {self.text_problem()}"
        # "ok" says the text is the job's module; the runs are named, and whatever fails
        named = ", ".join(self._stage_words([s for s in self.stages if s.behavioural]))
        # a hand-edited file's text is said in words: the stages list what it does
        bad = self._stage_words([s for s in self.stages if not s.ok and (s.behavioural or not self.edited)])
        stages = f"{named} bit-exact" if not bad else f"DIFFERS in {', '.join(bad)}"
        f64 = ""
        if self.float64:
            f64 = "; float64 " + ("within tolerance" if self.float64_ok else "OUT OF TOLERANCE")
        n = self.nominal_samples if self.nominal_samples is not None else max(
            (s.samples for s in self.stages), default=0)
        verdict = "ok  " if self.ok else "FAIL"
        if self.hand_edited:
            verdict = "NOT PROVEN: hand-edited" if self.behaviour_ok else "FAIL (hand-edited)"
            where = self.text_stage.first.signal
            return (f"{verdict} {self.module}: {where} is not what {self.job} generates; the behaviour:"
                    f" {n} samples; {stages}{f64}; {self.overruns} overrun(s)")
        return f"{verdict} {self.module}: {n} samples; {stages}{f64}; {self.overruns} overrun(s)"

    def lines(self) -> list[str]:
        """The summary, the notes and, for a failed module, its first difference."""
        out = [self.summary(), *(f"     note: {note}" for note in self.notes)]
        if self.hand_edited and not self.edited:
            out.append("     run fswgen generate; or, to compare a hand-edited module's behaviour (it is then not"
                       " proven), fswgen verify --edited")
        elif self.hand_edited:
            out.append(f"     {self.text_problem()}")
            if not self.behaviour_ok:
                out.append(f"     first difference: {self.first_problem()}")
        elif not self.ok:
            out.append(f"     first difference: {self.first_problem()}")
        return out

    def to_dict(self) -> dict:
        return {
            "module": self.module, "job": self.job, "kind": self.kind, "ok": self.ok,
            "proven": not self.hand_edited, "edited": self.edited, "behaviour_ok": self.behaviour_ok,
            "stages": {s.name: s.to_dict() for s in self.stages}, "float64": self.float64,
            "overruns": self.overruns, "max_trap_duration_s": self.max_trap_s,
            "first_problem": self.first_problem(), "notes": self.notes,
        }
