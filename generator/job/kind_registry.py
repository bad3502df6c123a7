"""The registry of module kinds: job.kind names the object that owns everything that kind does differently.

A module kind (fswgen.kinds: the weld, the step test) owns its template and context, its job sections, its
load and envelope checks, its log columns, its sample period key, its reference model, its header lines and its
verify stages (fswgen.kinds.base.ModuleKind documents the hooks). The job layer sits below fswgen.kinds and never
imports it: a Job reaches its kind through the object this registry hands out (Job.module_kind). The registry
names each kind's class by module and loads it by name (importlib) the first time a job of that kind is read:
the one sanctioned edge from a lower layer to a higher one, as a plugin registry's. A kind module is light to
import (it imports jinja2, the interpreter or verification inside its hooks only), so loading a job stays light.

Registering a kind is one line of BUILTIN_KINDS (docs/development.md, "Add a module kind").
"""

from __future__ import annotations

import importlib
from functools import cache

#: job.kind -> "module:Class" of its ModuleKind, in the order the job-file reference lists their sections
BUILTIN_KINDS = {
    "weld": "fswgen.kinds.weld:Weld",
    "steptest": "fswgen.kinds.steptest:StepTest",
    "corrtest": "fswgen.kinds.corrtest:CorrTest",
}


def kind_names() -> tuple[str, ...]:
    """The values job.kind may take (no kind is loaded)."""
    return tuple(BUILTIN_KINDS)


@cache
def module_kind(name: str):
    """The ModuleKind object of job.kind ``name``, loaded once; KeyError for a name no kind registers."""
    module_name, _, class_name = BUILTIN_KINDS[name].partition(":")
    kind = getattr(importlib.import_module(module_name), class_name)()
    if kind.name != name:  # pragma: no cover - a registration error
        raise RuntimeError(f"{BUILTIN_KINDS[name]} is registered as kind {name!r} but names itself {kind.name!r}")
    return kind


def module_kinds() -> dict:
    """{job.kind: ModuleKind} of every registered kind, in registration order."""
    return {name: module_kind(name) for name in BUILTIN_KINDS}
