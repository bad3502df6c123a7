"""Pendant dialogs from a script of answers, reading files, loopback sockets (DESIGN.md
"Pendant dialogs, reading files, sockets"). Expected values follow ABB's instruction pages as
recalled there (TPReadFK returns the key number 1-5, ReadStr "EOF" at the end of the file, ReadNum
EOF_NUM, ReadBin EOF_BIN = -1, ERR_SOCK_TIMEOUT after \\Time ...)."""
from __future__ import annotations

import os
import socket
import subprocess
import sys
import threading

import pytest

from fswgen.reference.rapid import (ERRNUM, Hooks, RapidRuntimeError, RapidSemanticError,
                                    VirtualController, load_program)


def prog(body: str, decls: str = ""):
    return load_program(f"MODULE T\n{decls}\nPROC main()\n{body}\nENDPROC\nENDMODULE\n", "t.mod")


def run(body, decls="", **kw):
    return VirtualController(prog(body, decls), **kw).run()


def fails(body, decls="", **kw) -> str:
    with pytest.raises(RapidRuntimeError) as e:
        run(body, decls, **kw)
    return str(e.value)


# ====================================================================== pendant
FK = 'TPReadFK k, "Go on?", "Yes", "No", stEmpty, stEmpty, "Stop";\nTPWrite "k=" \\Num:=k;'


@pytest.mark.parametrize("answer, key", [("1", 1), ("2", 2), ("5", 5), ("stop", 5), ("No", 2)])
def test_tpreadfk_returns_the_number_of_the_key_pressed(answer, key):
    r = run(FK, "VAR num k;", pendant_answers=[answer])
    names = {1: "Yes", 2: "No", 5: "Stop"}
    assert r.tp_lines == ["Go on?", f">> {key} {names[key]}", f"k={key}"]


@pytest.mark.parametrize("answer", ["3", "4", "6", "0", "Maybe"])
def test_tpreadfk_key_without_text_or_unknown_is_a_bad_answer(answer):
    assert "ERR_ANSWER" in fails(FK, "VAR num k;", pendant_answers=[answer])


def test_no_answer_left_stops_the_run_naming_the_line():
    msg = fails("TPReadNum n, \"a\";\nTPReadNum n, \"b\";", "VAR num n;", pendant_answers=["1"])
    assert msg.startswith("t.mod:5: ERR_TP_NO_CLIENT: no pendant answer left for TPReadNum")


def test_no_answer_left_is_not_caught_by_an_error_handler():
    msg = fails('TPReadNum n, "a";\nERROR\nTPWrite "handled";\nTRYNEXT;', "VAR num n;")
    assert "ERR_TP_NO_CLIENT" in msg


def test_maxtime_without_an_answer_raises_err_tp_maxtime_after_maxtime():
    r = run('TPReadNum n, "How many?" \\MaxTime:=3;\nERROR\nTPWrite "max " \\Bool:=ERRNO=ERR_TP_MAXTIME;\nTRYNEXT;',
            "VAR num n;")
    assert r.tp_lines == ["How many?", ">> ERR_TP_MAXTIME", "max TRUE"]
    assert r.end_time_s == 3.0


def test_breakflag_holds_the_error_instead_of_the_handler():
    body = ('TPReadFK k, "q", "A", "B", "", "", "" \\MaxTime:=1 \\BreakFlag:=bf;\n'
            'TPWrite "bf " \\Bool:=bf=ERR_TP_MAXTIME;\n'
            'TPReadFK k, "q", "A", "B", "", "", "" \\MaxTime:=1 \\BreakFlag:=bf;\n'
            'TPWrite "bf=0 " \\Bool:=bf=0;\nTPWrite "k=" \\Num:=k;')
    r = run(body, "VAR num k;\nVAR errnum bf;", pendant_answers=["<timeout>", "2"])
    assert r.tp_lines == ["q", ">> ERR_TP_MAXTIME", "bf TRUE", "q", ">> 2 B", "bf=0 TRUE", "k=2"]


def test_timeout_answer_without_maxtime_waits_until_the_time_limit():
    r = run('TPReadNum n, "a";', "VAR num n;", pendant_answers=["<timeout>"], max_time_s=5)
    assert r.stop_reason == "max_time" and r.end_time_s == 5.0


def test_dibreak_ends_the_dialog_when_the_input_is_1():
    hooks = Hooks(digital_input=lambda name, t: 1.0)
    msg = fails('TPReadFK k, "q", "A", "", "", "", "" \\DIBreak:=diStop;', "VAR num k;",
                signals={"diStop": "di"}, hooks=hooks, pendant_answers=["1"])
    assert "ERR_TP_DIBREAK" in msg
    r = run('TPReadFK k, "q", "A", "", "", "", "" \\DIBreak:=diStop;\nTPWrite "k=" \\Num:=k;', "VAR num k;",
            signals={"diStop": "di"}, pendant_answers=["1"])
    assert r.tp_lines[-1] == "k=1"


def test_tpreadnum_and_dnum_answers():
    r = run('TPReadNum n, "n?";\nTPWrite "" \\Num:=n*2;\nTPReadDnum d, "d?";\nTPWrite "" \\Dnum:=d;',
            "VAR num n;\nVAR dnum d;", pendant_answers=["2.5", "123456789.5"])
    assert r.tp_lines == ["n?", ">> 2.5", "5", "d?", ">> 123456789.5", "123456789.5"]
    assert "ERR_ANSWER" in fails('TPReadNum n, "n?";', "VAR num n;", pendant_answers=["ten"])


def test_uimsgbox_result_constants():
    body = ('UIMsgBox \\Header:="Check", "Part OK?" \\Buttons:=btnYesNo \\Result:=r;\n'
            'IF r = resYes TPWrite "yes";\nIF r = resNo TPWrite "no";\n'
            'UIMsgBox "Done" \\Result:=r;\nTPWrite "ok " \\Bool:=r=resOK;')
    r = run(body, "VAR btnres r;", pendant_answers=["no", "1"])
    assert r.tp_lines == ["Check", "Part OK?", ">> No", "no", "Done", ">> OK", "ok TRUE"]
    assert "ERR_ANSWER" in fails('UIMsgBox "x" \\Buttons:=btnOKCancel;', pendant_answers=["Yes"])


def test_uimessagebox_btnarray_returns_the_index_and_defaultbtn_on_timeout():
    body = ('b := UIMessageBox(\\Message:="Pick" \\BtnArray:=names);\nTPWrite "b=" \\Num:=b;\n'
            'b := UIMessageBox(\\Message:="Again" \\Buttons:=btnOKCancel \\DefaultBtn:=resCancel'
            ' \\MaxTime:=1 \\BreakFlag:=bf);\nTPWrite "b=" \\Num:=b;')
    r = run(body, 'VAR num b;\nVAR errnum bf;\nVAR string names{3} := ["Left", "Right", "Up"];',
            pendant_answers=["Right"])
    assert r.tp_lines == ["Pick", ">> Right", "b=2", "Again", ">> ERR_TP_MAXTIME", f"b={5}"]


def test_uinumentry_limits_and_errors():
    body = ('n := UINumEntry(\\Message:="Speed" \\InitValue:=5 \\MinValue:=1 \\MaxValue:=10 \\AsInteger);\n'
            'TPWrite "" \\Num:=n;')
    assert run(body, "VAR num n;", pendant_answers=["7"]).tp_lines == ["Speed", ">> 7", "7"]
    for bad in ("11", "2.5"):
        assert "ERR_ANSWER" in fails(body, "VAR num n;", pendant_answers=[bad])
    handled = '\nERROR\nTPWrite "e" \\Num:=ERRNO;\nTRYNEXT;'
    for args, err in (("\\MinValue:=3 \\MaxValue:=1", "ERR_UI_MAXMIN"),
                      ("\\InitValue:=0 \\MinValue:=1 \\MaxValue:=3", "ERR_UI_INITVALUE"),
                      ("\\InitValue:=1.5 \\AsInteger", "ERR_UI_NOTINT")):
        r = run(f"n := UINumEntry({args});" + handled, "VAR num n;", pendant_answers=["1"])
        assert r.tp_lines == [f"e{ERRNUM[err]:g}"]


def test_uialphaentry_returns_the_text():
    r = run('s := UIAlphaEntry(\\Header:="Name" \\Message:="Part?" \\InitString:="x");\nTPWrite "got " + s;',
            "VAR string s;", pendant_answers=["Flange 7"])
    assert r.tp_lines == ["Name", "Part?", ">> Flange 7", "got Flange 7"]


def test_pendant_lines_reach_the_tpwrite_hook():
    seen = []
    run(FK, "VAR num k;", pendant_answers=["1"], hooks=Hooks(tpwrite=seen.append))
    assert seen == ["Go on?", ">> 1 Yes", "k=1"]


def test_answers_are_per_run():
    vc = VirtualController(prog(FK, "VAR num k;"), pendant_answers=["2"])
    assert vc.run().tp_lines == vc.run().tp_lines


def test_tpanswer_must_be_a_variable():
    with pytest.raises(RapidSemanticError):
        prog('TPReadNum 3, "x";')


def test_cli_answer_option(tmp_path):
    (tmp_path / "q.mod").write_text("MODULE Q\nVAR num k;\nPROC main()\n" + FK + "\nENDPROC\nENDMODULE\n")
    r = subprocess.run([sys.executable, "-m", "fswgen.cli", "run", "q.mod", "--answer", "5"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines() == ["Go on?", ">> 5 Stop", "k=5"]
    r = subprocess.run([sys.executable, "-m", "fswgen.cli", "run", "q.mod"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "q.mod:4: ERR_TP_NO_CLIENT: no pendant answer left" in r.stderr
    assert "Traceback" not in r.stderr


# ====================================================================== reading files
def files_run(tmp_path, body, decls="VAR iodev f;\nVAR string s;\nVAR num n;", **kw):
    return VirtualController(prog(body, decls), files_dir=tmp_path, **kw).run()


def test_readstr_lines_then_eof(tmp_path):
    (tmp_path / "a.txt").write_bytes(b"first\nsecond line\n")
    body = ('Open "HOME:" \\File:="a.txt", f \\Read;\nFOR i FROM 1 TO 4 DO\n  TPWrite "[" + ReadStr(f) + "]";\n'
            'ENDFOR\nClose f;')
    assert files_run(tmp_path, body).tp_lines == ["[first]", "[second line]", "[EOF]", "[EOF]"]


def test_readstr_last_line_without_newline_then_eof(tmp_path):
    (tmp_path / "a.txt").write_bytes(b"x\ny")
    body = 'Open "HOME:" \\File:="a.txt", f \\Read;\nTPWrite ReadStr(f);\nTPWrite ReadStr(f);\nTPWrite ReadStr(f);'
    assert files_run(tmp_path, body).tp_lines == ["x", "y", "EOF"]


def test_readstr_removecr_delim_discardheaders(tmp_path):
    (tmp_path / "a.txt").write_bytes(b"pc line\r\n,,12;x\n")
    body = ('Open "HOME:" \\File:="a.txt", f \\Read;\nTPWrite "[" + ReadStr(f \\RemoveCR) + "]";\n'
            'TPWrite "[" + ReadStr(f \\Delim:=",;" \\DiscardHeaders) + "]";\n'
            'TPWrite "[" + ReadStr(f \\Delim:=",;") + "]";')
    assert files_run(tmp_path, body).tp_lines == ["[pc line]", "[12]", "[x\n]"]


def test_readstr_stops_after_80_characters(tmp_path):
    (tmp_path / "a.txt").write_bytes(b"a" * 85 + b"\n")
    body = ('Open "HOME:" \\File:="a.txt", f \\Read;\ns := ReadStr(f);\nTPWrite "" \\Num:=StrLen(s);\n'
            'TPWrite ReadStr(f);')
    assert files_run(tmp_path, body).tp_lines == ["80", "aaaaa"]


def test_readnum_numbers_eof_num_and_rcvdata(tmp_path):
    (tmp_path / "n.txt").write_bytes(b"12.5\n-3E2\nabc\n")
    body = ('Open "HOME:" \\File:="n.txt", f \\Read;\nTPWrite "" \\Num:=ReadNum(f);\nTPWrite "" \\Num:=ReadNum(f);\n'
            'n := ReadNum(f);\nERROR\nTPWrite "rcv " \\Bool:=ERRNO=ERR_RCVDATA;\nn := ReadNum(f);\n'
            'TPWrite "eof " \\Bool:=n=EOF_NUM;\nTPWrite "" \\Num:=EOF_NUM;\nRETURN;')
    assert files_run(tmp_path, body).tp_lines == ["12.5", "-300", "rcv TRUE", "eof TRUE", "9.998E+36"]


def test_readbin_bytes_then_eof_bin_and_rewind(tmp_path):
    (tmp_path / "b.bin").write_bytes(bytes([0, 200, 10]))
    body = ('Open "HOME:" \\File:="b.bin", f \\Read;\nFOR i FROM 1 TO 4 DO\n  TPWrite "" \\Num:=ReadBin(f);\nENDFOR\n'
            'Rewind f;\nTPWrite "" \\Num:=ReadBin(f);\nTPWrite "" \\Bool:=EOF_BIN=-1;')
    assert files_run(tmp_path, body).tp_lines == ["0", "200", "10", "-1", "0", "TRUE"]


def test_writebin_writestrbin_readstrbin_round_trip(tmp_path):
    body = ('Open "HOME:" \\File:="o.bin", f \\Bin;\nWriteBin f, buf, 3;\nWriteStrBin f, "ok";\nClose f;\n'
            'Open "HOME:" \\File:="o.bin", f \\Read;\nTPWrite ReadStrBin(f, 4);\nTPWrite ReadStrBin(f, 4);'
            '\nTPWrite ReadStrBin(f, 4);')
    r = files_run(tmp_path, body, "VAR iodev f;\nVAR num buf{4} := [72, 105, 33, 999];")
    assert r.tp_lines == ["Hi!o", "k", "EOF"]
    assert (tmp_path / "o.bin").read_bytes() == b"Hi!ok"
    assert "ERR_ARGVALERR" in fails('Open "HOME:" \\File:="p.bin", f \\Bin;\nWriteBin f, buf, 4;',
                                    "VAR iodev f;\nVAR num buf{4} := [72, 105, 33, 999];", files_dir=tmp_path)


def test_read_from_a_file_open_for_writing_and_write_to_one_open_for_reading(tmp_path):
    (tmp_path / "a.txt").write_text("x\n")
    handler = "\nERROR\nTPWrite \"acc \" \\Bool:=ERRNO=ERR_FILEACC;\nTRYNEXT;"
    r = files_run(tmp_path, 'Open "HOME:" \\File:="w.txt", f \\Write;\ns := ReadStr(f);' + handler)
    assert r.tp_lines == ["acc TRUE"]
    r = files_run(tmp_path, 'Open "HOME:" \\File:="a.txt", f \\Read;\nWrite f, "y";' + handler)
    assert r.tp_lines == ["acc TRUE"]
    assert (tmp_path / "a.txt").read_text() == "x\n"
    assert "a.txt" not in r.files    # reading writes nothing


def test_open_read_of_a_missing_file_is_err_fileopen(tmp_path):
    assert "ERR_FILEOPEN" in fails('Open "HOME:" \\File:="none.txt", f \\Read;', "VAR iodev f;", files_dir=tmp_path)


@pytest.mark.skipif(not hasattr(os, "symlink"), reason="POSIX")
def test_read_refuses_links_and_fifos(tmp_path):
    secret = tmp_path.parent / "secret.txt"
    secret.write_text("secret\n")
    (tmp_path / "l.txt").symlink_to(secret)
    assert "symbolic link" in fails('Open "HOME:" \\File:="l.txt", f \\Read;', "VAR iodev f;", files_dir=tmp_path)
    os.mkfifo(tmp_path / "p")
    assert "not a regular file" in fails('Open "HOME:" \\File:="p", f \\Read;', "VAR iodev f;", files_dir=tmp_path)
    assert "ERR_FILEOPEN" in fails('Open "HOME:" \\File:="../secret.txt", f \\Read;', "VAR iodev f;",
                                   files_dir=tmp_path)


def test_read_back_in_memory_a_file_written_in_the_same_run():
    body = ('Open "HOME:" \\File:="m.txt", f \\Write;\nWrite f, "one";\nWrite f, "2";\nClose f;\n'
            'Open "HOME:" \\File:="m.txt", f \\Read;\nTPWrite ReadStr(f);\nTPWrite "" \\Num:=ReadNum(f)+1;\n'
            'TPWrite ReadStr(f);')
    r = run(body, "VAR iodev f;")
    assert r.tp_lines == ["one", "3", "EOF"]
    assert "ERR_FILEOPEN" in fails('Open "HOME:" \\File:="none.txt", f \\Read;', "VAR iodev f;")


def test_a_large_file_is_read_in_chunks(tmp_path):
    (tmp_path / "big.txt").write_bytes(b"0123456789\n" * 20000)
    body = ('Open "HOME:" \\File:="big.txt", f \\Read;\ns := ReadStr(f);\nWHILE s <> "EOF" DO\n  Incr n;\n'
            '  s := ReadStr(f);\nENDWHILE\nTPWrite "" \\Num:=n;')
    assert files_run(tmp_path, body).tp_lines == ["20000"]


# ====================================================================== sockets
def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


ECHO_SERVER = """
VAR socketdev server;
VAR socketdev client;
VAR string msg;
VAR string peer;
"""
ECHO_BODY = """
TPReadNum port, "port?";
SocketCreate server;
SocketBind server, "127.0.0.1", port;
SocketListen server;
SocketAccept server, client \\ClientAddress:=peer \\Time:=20;
TPWrite "client " + peer;
WHILE msg <> "quit" DO
  SocketReceive client \\Str:=msg \\Time:=20;
  SocketSend client \\Str:="echo " + msg;
ENDWHILE
SocketClose client;
SocketClose server;
TPWrite "status " \\Num:=SocketGetStatus(server);
"""


def test_rapid_echo_server_and_a_python_client():
    port = free_port()
    vc = VirtualController(prog(ECHO_BODY, ECHO_SERVER + "VAR num port;"), pendant_answers=[str(port)],
                           socket_max_wait_s=20, allow_sockets=[f"127.0.0.1:{port}"])
    out = {}
    th = threading.Thread(target=lambda: out.setdefault("r", vc.run()), daemon=True)
    th.start()
    replies = []
    for _ in range(400):     # until the server listens (bounded: 400 x 50 ms)
        try:
            c = socket.create_connection(("127.0.0.1", port), timeout=20)
            break
        except OSError:
            th.join(0.05)
    with c:
        for word in ("hello", "quit"):
            c.sendall(word.encode())
            replies.append(c.recv(100).decode())
    th.join(30)
    assert replies == ["echo hello", "echo quit"]
    assert out["r"].tp_lines == ["port?", f">> {port}", "client 127.0.0.1", "status 5"]


def test_rapid_client_and_a_python_server():
    port = free_port()
    srv = socket.socket()
    srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    srv.bind(("127.0.0.1", port))
    srv.listen(1)
    got = []

    def serve():
        conn, _ = srv.accept()
        with conn:
            got.append(conn.recv(100))
            conn.sendall(bytes([1, 2, 3, 250]))

    th = threading.Thread(target=serve, daemon=True)
    th.start()
    body = f"""
SocketCreate c;
SocketConnect c, "localhost", {port} \\Time:=10;
TPWrite "status " \\Num:=SocketGetStatus(c);
SocketSend c \\Data:=out \\NoOfBytes:=2;
SocketReceive c \\Data:=inp \\ReadNoOfBytes:=4 \\NoRecBytes:=n \\Time:=10;
TPWrite "n=" \\Num:=n;
TPWrite "" \\Num:=inp{{4}};
SocketReceive c \\Str:=s \\Time:=10;
ERROR
  TPWrite "closed " \\Bool:=ERRNO=ERR_SOCK_CLOSED;
  SocketClose c;
  RETURN;
"""
    r = run(body, "VAR socketdev c;\nVAR byte out{3} := [104, 105, 33];\nVAR byte inp{5};\nVAR num n;\nVAR string s;",
            socket_max_wait_s=10, allow_sockets=[f"127.0.0.1:{port}"])
    th.join(10)
    srv.close()
    assert got == [b"hi"]
    assert r.tp_lines == ["status 2", "n=4", "250", "closed TRUE"]


def test_socket_status_sequence_and_one_task_loopback():
    port = free_port()
    body = f"""
TPWrite "" \\Num:=SocketGetStatus(s);
SocketCreate s;
TPWrite "" \\Num:=SocketGetStatus(s);
SocketBind s, "127.0.0.1", {port};
TPWrite "" \\Num:=SocketGetStatus(s);
SocketListen s;
TPWrite "" \\Num:=SocketGetStatus(s);
SocketCreate c;
SocketConnect c, "127.0.0.1", {port} \\Time:=5;
SocketAccept s, a \\Time:=5;
TPWrite "" \\Num:=SocketGetStatus(a);
SocketSend c \\Str:="abcdef";
SocketReceive a \\Str:=t \\ReadNoOfBytes:=4 \\Time:=5;
TPWrite t;
SocketReceive a \\Str:=t \\Time:=5;
TPWrite t;
SocketClose s;
TPWrite "" \\Num:=SocketGetStatus(s);
"""
    r = run(body, "VAR socketdev s;\nVAR socketdev c;\nVAR socketdev a;\nVAR string t;",
            socket_max_wait_s=5, allow_sockets=[f"127.0.0.1:{port}"])
    # SOCKET_CLOSED 5 (never created), CREATED 1, BOUND 3, LISTENING 4, CONNECTED 2
    assert r.tp_lines == ["5", "1", "3", "4", "2", "abcd", "ef", "5"]


def test_receive_timeout_advances_the_simulated_clock_by_the_wait():
    port = free_port()
    body = f"""
SocketCreate s;
SocketBind s, "127.0.0.1", {port};
SocketListen s;
SocketCreate c;
SocketConnect c, "127.0.0.1", {port};
SocketAccept s, a;
SocketReceive a \\Str:=t \\Time:=0.2;
ERROR
  TPWrite "timeout " \\Bool:=ERRNO=ERR_SOCK_TIMEOUT;
  RETURN;
"""
    r = run(body, "VAR socketdev s;\nVAR socketdev c;\nVAR socketdev a;\nVAR string t;",
            socket_max_wait_s=5, allow_sockets=[f"127.0.0.1:{port}"])
    assert r.tp_lines == ["timeout TRUE"]
    assert r.end_time_s >= 0.2


def test_socket_max_wait_bounds_wait_max():
    port = free_port()
    body = f"""
SocketCreate s;
SocketBind s, "127.0.0.1", {port};
SocketListen s;
SocketAccept s, a \\Time:=WAIT_MAX;
ERROR
  TPWrite "timeout " \\Bool:=ERRNO=ERR_SOCK_TIMEOUT;
  RETURN;
"""
    r = run(body, "VAR socketdev s;\nVAR socketdev a;", socket_max_wait_s=0.1, allow_sockets=[f"127.0.0.1:{port}"])
    assert r.tp_lines == ["timeout TRUE"]
    assert r.end_time_s < 60


@pytest.mark.parametrize("addr", ["192.168.125.1", "0.0.0.0", "10.0.0.1", "example.com", ""])
def test_only_the_loopback_interface(addr):
    for instr in (f'SocketConnect s, "{addr}", 1025;', f'SocketBind s, "{addr}", 1025;'):
        r = run("SocketCreate s;\n" + instr
                + '\nERROR\nTPWrite "refused " \\Bool:=ERRNO=ERR_SOCK_ADDR_INVALID;\nRETURN;', "VAR socketdev s;")
        assert r.tp_lines == ["refused TRUE"]


def test_socket_state_errors():
    cases = [("SocketSend s \\Str:=\"x\";", "ERR_SOCK_CLOSED"),
             ("SocketCreate s;\nSocketListen s;", "ERR_SOCK_NOT_BOUND"),
             ("SocketCreate s;\nSocketSend s \\Str:=\"x\";", "ERR_SOCK_NOT_CONN"),
             ("SocketCreate s;\nSocketCreate s;", "ERR_SOCK_UNSPEC")]
    for body, err in cases:
        assert f": {err}:" in fails(body, "VAR socketdev s;")


def test_sockets_left_open_are_closed_at_the_end_of_the_run():
    port = free_port()
    run(f'SocketCreate s;\nSocketBind s, "127.0.0.1", {port};\nSocketListen s;', "VAR socketdev s;",
        allow_sockets=[f"127.0.0.1:{port}"])
    with socket.socket() as t:     # the port is free again
        t.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        t.bind(("127.0.0.1", port))


def test_rawbytes_len_and_clear():
    port = free_port()
    body = f"""
SocketCreate s;
SocketBind s, "127.0.0.1", {port};
SocketListen s;
SocketCreate c;
SocketConnect c, "127.0.0.1", {port};
SocketAccept s, a;
SocketSend c \\Str:="12345";
SocketReceive a \\RawData:=rb \\ReadNoOfBytes:=5;
TPWrite "" \\Num:=RawBytesLen(rb);
ClearRawBytes rb \\FromIndex:=3;
TPWrite "" \\Num:=RawBytesLen(rb);
SocketSend a \\RawData:=rb;
SocketReceive c \\Str:=t;
TPWrite t;
ClearRawBytes rb;
TPWrite "" \\Num:=RawBytesLen(rb);
"""
    r = run(body, "VAR socketdev s;\nVAR socketdev c;\nVAR socketdev a;\nVAR string t;\nVAR rawbytes rb;",
            socket_max_wait_s=5, allow_sockets=[f"127.0.0.1:{port}"])
    assert r.tp_lines == ["5", "2", "12", "0"]


def test_a_zero_time_is_a_timeout_when_nothing_is_there():
    port = free_port()
    body = f"""
SocketCreate s;
SocketBind s, "127.0.0.1", {port};
SocketListen s;
SocketAccept s, a \\Time:=0;
ERROR
  TPWrite "accept " \\Bool:=ERRNO=ERR_SOCK_TIMEOUT;
  SocketCreate c;
  SocketConnect c, "127.0.0.1", {port};
  SocketAccept s, a \\Time:=0;
  SocketReceive a \\Str:=t \\Time:=0;
  TPWrite "not reached";
"""
    msg = fails(body, "VAR socketdev s;\nVAR socketdev c;\nVAR socketdev a;\nVAR string t;",
            socket_max_wait_s=5, allow_sockets=[f"127.0.0.1:{port}"])
    assert "ERR_SOCK_TIMEOUT: no data within 0 s" in msg


def test_pack_and_unpack_rawbytes():
    body = """
PackRawBytes 1.5, rb, 1 \\Float4;
PackRawBytes -2, rb, RawBytesLen(rb) + 1 \\IntX:=DINT;
PackRawBytes 258, rb \\Network, RawBytesLen(rb) + 1 \\IntX:=UINT;
PackRawBytes "AB", rb, RawBytesLen(rb) + 1 \\ASCII;
PackRawBytes 200, rb, RawBytesLen(rb) + 1 \\Hex1;
TPWrite "len " \\Num:=RawBytesLen(rb);
UnpackRawBytes rb, 1, x \\Float4;
TPWrite "" \\Num:=x;
UnpackRawBytes rb, 5, x \\IntX:=DINT;
TPWrite "" \\Num:=x;
UnpackRawBytes rb \\Network, 9, x \\IntX:=UINT;
TPWrite "" \\Num:=x;
UnpackRawBytes rb, 9, x \\IntX:=UINT;
TPWrite "" \\Num:=x;
UnpackRawBytes rb, 11, s \\ASCII:=2;
TPWrite s;
UnpackRawBytes rb, 13, x \\Hex1;
TPWrite "" \\Num:=x;
CopyRawBytes rb, 11, r2, 1 \\NoOfBytes:=2;
TPWrite "" \\Num:=RawBytesLen(r2);
"""
    r = run(body, "VAR rawbytes rb;\nVAR rawbytes r2;\nVAR num x;\nVAR string s;")
    # 4 (Float4) + 4 (DINT) + 2 (UINT) + 2 (ASCII) + 1 (Hex1) bytes; 258 big-endian read little-endian = 2*256+1
    assert r.tp_lines == ["len 13", "1.5", "-2", "258", "513", "AB", "200", "2"]


def test_rawbytes_bytes_on_the_wire_and_range_errors():
    port = free_port()
    srv = socket.socket()
    srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    srv.bind(("127.0.0.1", port))
    srv.listen(1)
    body = f"""
PackRawBytes 1, rb \\Network, 1 \\IntX:=UINT;
PackRawBytes -1, rb, 3 \\IntX:=SINT;
PackRawBytes 0.5, rb \\Network, 4 \\Float4;
SocketCreate c;
SocketConnect c, "127.0.0.1", {port} \\Time:=5;
SocketSend c \\RawData:=rb;
SocketClose c;
"""
    run(body, "VAR rawbytes rb;\nVAR socketdev c;",
            socket_max_wait_s=5, allow_sockets=[f"127.0.0.1:{port}"])
    conn, _ = srv.accept()
    with conn:
        data = conn.recv(100)
    srv.close()
    assert data == b"\x00\x01\xff" + bytes.fromhex("3f000000")
    for bad, err in (("PackRawBytes 70000, rb, 1 \\IntX:=UINT;", "ERR_ARGVALERR"),
                     ("PackRawBytes 1.5, rb, 1 \\IntX:=DINT;", "ERR_ARGVALERR"),
                     ("PackRawBytes 1, rb, 3 \\Hex1;", "ERR_OUTOFBND"),
                     ("UnpackRawBytes rb, 1, x \\Float4;", "ERR_OUTOFBND"),
                     ("PackRawBytes \"A\", rb, 1 \\Float4;", "ERR_ARGVALERR")):
        assert f": {err}:" in fails(bad, "VAR rawbytes rb;\nVAR num x;")


# ====================================================================== no Python error escapes
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

_TRICKY = ["0", "1", "-1", "2.5", "80", "81", "255", "256", "1024", "1025", "65536", "3E38*10", "0/0", "-3E38*10",
           "1E9", "EOF_NUM", "WAIT_MAX", "DINT", "ULINT"]
_TEMPLATES = [
    "TPReadFK k, \"q\", \"A\", \"\", \"\", \"\", \"B\" \\MaxTime:={0};",
    "TPReadNum k, \"q\" \\MaxTime:={0} \\BreakFlag:=bf;",
    "k := UINumEntry(\\InitValue:={0} \\MinValue:={1} \\MaxValue:={2} \\AsInteger \\MaxTime:=1);",
    "UIMsgBox \"m\" \\Buttons:={0} \\Result:=k \\MaxTime:={1};",
    "k := UIMessageBox(\\Buttons:={0} \\DefaultBtn:={1} \\MaxTime:={2});",
    "Open \"HOME:\" \\File:=\"f.txt\", f \\Read;\ns := ReadStrBin(f, {0});",
    "Open \"HOME:\" \\File:=\"f.txt\", f \\Read;\nk := ReadNum(f \\Delim:=\"{0}\");",
    "Open \"HOME:\" \\File:=\"o.bin\", f \\Bin;\nWriteBin f, b, {0};",
    "PackRawBytes {0}, rb, {1} \\IntX:={2};",
    "PackRawBytes {0}, rb \\Network, {1} \\Float4;\nUnpackRawBytes rb, {2}, k \\Float4;",
    "UnpackRawBytes rb, {0}, s \\ASCII:={1};",
    "ClearRawBytes rb \\FromIndex:={0};",
    "CopyRawBytes rb, {0}, rb, {1} \\NoOfBytes:={2};",
    "SocketCreate sk;\nSocketBind sk, \"127.0.0.1\", {0};",
    "SocketCreate sk;\nSocketConnect sk, \"127.0.0.1\", {0} \\Time:={1};",
    "SocketCreate sk;\nSocketReceive sk \\Str:=s \\ReadNoOfBytes:={0} \\Time:={1};",
    "SocketSend sk \\Data:=b \\NoOfBytes:={0};",
]
_DECLS = ("VAR num k;\nVAR errnum bf;\nVAR iodev f;\nVAR string s;\nVAR num b{3} := [1, 2, 300];\n"
          "VAR rawbytes rb;\nVAR socketdev sk;")


@settings(max_examples=int(os.environ.get("LIBIO_EXAMPLES", "30")), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from(_TEMPLATES), st.lists(st.sampled_from(_TRICKY), min_size=3, max_size=3),
       st.lists(st.text(max_size=6), max_size=2))
def test_odd_arguments_give_rapid_errors_only(tmp_path, template, values, answers):
    (tmp_path / "f.txt").write_text("12\n")
    body = template.format(*values)
    try:
        VirtualController(prog(body, _DECLS), files_dir=tmp_path, pendant_answers=answers,
                          socket_max_wait_s=0.05, max_time_s=100).run()
    except RapidRuntimeError:
        pass


def test_uilistview_returns_the_item_and_the_button():
    body = ('k := UIListView(\\Header:="Choose", menu);\nTPWrite "k=" \\Num:=k;\n'
            'k := UIListView(\\Result:=r \\Header:="Choose", menu \\Buttons:=btnOKCancel);\n'
            'TPWrite "k=" \\Num:=k;\nTPWrite "cancel " \\Bool:=r=resCancel;\n'
            'k := UIListView(menu \\DefaultIndex:=2 \\MaxTime:=1 \\BreakFlag:=bf);\nTPWrite "k=" \\Num:=k;')
    r = run(body, 'VAR listitem menu{3} := [["", "Weld"], ["", "Clean"], ["", "Home"]];\nVAR btnres r;\n'
                  'VAR num k;\nVAR errnum bf;', pendant_answers=["home", "2|Cancel"])
    items = ["1 Weld", "2 Clean", "3 Home"]
    assert r.tp_lines == (["Choose"] + items + [">> 3 Home", "k=3", "Choose"] + items
                          + [">> 2 Clean | Cancel", "k=2", "cancel TRUE"] + items + [">> ERR_TP_MAXTIME", "k=2"])
