"""The module kinds: one class per kind of generated module, each in its own file (weld, steptest, corrtest).

A kind owns what its modules do differently (fswgen.kinds.base.ModuleKind lists the hooks); the job layer
finds a kind by name through fswgen.job.kind_registry, which is where a new kind is registered.
"""
