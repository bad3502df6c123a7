"""Sockets are off unless the user allows an address: a program (fswgen run, a cell run as verify
makes it) never reaches a host's service it was not given (reference/rapid/DESIGN.md, "Sockets")."""

from __future__ import annotations

import socket
import threading

import pytest

from cli_run import fswgen

CONNECT = """MODULE Probe
  VAR socketdev s;
  PROC main()
    SocketCreate s;
    SocketConnect s, "127.0.0.1", {port} \\Time:=2;
    SocketSend s \\Str:="hello";
    SocketClose s;
    TPWrite "sent";
  ERROR
    TRYNEXT;
  ENDPROC
ENDMODULE
"""


class Listener:
    """A real loopback listener that counts the connections it accepts."""

    def __init__(self):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1]
        self.connections = 0
        self.stop = False
        self.th = threading.Thread(target=self._serve, daemon=True)
        self.th.start()

    def _serve(self):
        while not self.stop:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            self.connections += 1
            conn.close()

    def close(self):
        self.stop = True
        self.th.join(5)
        self.sock.close()


@pytest.fixture
def listener():
    ln = Listener()
    yield ln
    ln.close()


def test_a_program_cannot_reach_a_local_listener_by_default(tmp_path, listener):
    (tmp_path / "p.mod").write_text(CONNECT.format(port=listener.port))
    res = fswgen("run", "p.mod", cwd=tmp_path, timeout=30)
    assert res.returncode == 1
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    assert f"SocketConnect 127.0.0.1:{listener.port}: sockets are off in this run" in lines[0]
    assert f"--allow-socket 127.0.0.1:{listener.port}" in lines[0]
    assert res.stdout == ""
    listener.close()
    assert listener.connections == 0


def test_an_allowed_address_is_reached(tmp_path, listener):
    (tmp_path / "p.mod").write_text(CONNECT.format(port=listener.port))
    res = fswgen("run", "p.mod", "--allow-socket", f"localhost:{listener.port}", cwd=tmp_path, timeout=30)
    assert res.returncode == 0, res.stderr
    assert res.stdout == "sent\n"
    listener.close()
    assert listener.connections == 1


def test_a_cell_run_never_opens_a_socket(listener):
    """What verify runs: run_cell without allow_sockets; the attempt is on the error."""
    from fswgen.reference.cell import Wiring, run_cell
    from fswgen.reference.rapid import RapidRuntimeError, load_program

    prog = load_program(CONNECT.format(port=listener.port), "p.mod")
    with pytest.raises(RapidRuntimeError) as ei:
        run_cell(prog, Wiring(depth0_mm=4.5), None)
    assert ei.value.socket_attempts == [{"instruction": "SocketConnect", "address": "127.0.0.1",
                                         "port": listener.port, "allowed": False, "time_s": 0.0}]
    listener.close()
    assert listener.connections == 0


@pytest.mark.parametrize("spec", ["192.168.1.1:80", "127.0.0.1", "localhost:0", "127.0.0.1:x"])
def test_allow_socket_takes_a_loopback_address_and_port(tmp_path, spec):
    (tmp_path / "p.mod").write_text(CONNECT.format(port=1))
    res = fswgen("run", "p.mod", "--allow-socket", spec, cwd=tmp_path)
    assert res.returncode == 2 and "--allow-socket" in res.stderr and "loopback" in res.stderr, res.stderr
    assert len(res.stderr.splitlines()) == 1
