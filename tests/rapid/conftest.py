import textwrap

import pytest

from fswgen.reference.rapid import Hooks, VirtualController, load_program


class Runner:
    """run(body) wraps RAPID text in a module when it has no MODULE line; returns (vc, result)."""

    def __init__(self, tmp_path):
        self.tmp_path = tmp_path

    def load(self, src, filename="t.mod", target="irc5", **kw):
        src = textwrap.dedent(src)
        if "MODULE" not in src.upper().split("PROC")[0]:
            src = "MODULE T\n" + src + "\nENDMODULE\n"
        return load_program(src, filename, target, **kw)

    def __call__(self, src, signals=None, hooks=None, target="irc5", files=False, **vc_kw):
        prog = self.load(src, target=target)
        vc = VirtualController(prog, files_dir=self.tmp_path if files else None,
                               signals=signals or {}, hooks=hooks, **vc_kw)
        return vc, vc.run()


@pytest.fixture
def rapid(tmp_path):
    return Runner(tmp_path)


@pytest.fixture
def Hooks_():
    return Hooks
