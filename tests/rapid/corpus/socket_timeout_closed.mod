! source: RAPID reference manual, SocketReceive \Time and errors: no data within the time is ERR_SOCK_TIMEOUT; a connection the peer closed is ERR_SOCK_CLOSED
! sockets: 127.0.0.1:52843
MODULE CorpusSocketTimeout
  CONST num port := 52843;
  VAR socketdev server;
  VAR socketdev client;
  VAR socketdev conn;
  VAR string msg;
  VAR num tries := 0;
  PROC main()
    SocketCreate server;
    SocketBind server, "127.0.0.1", port;
    SocketListen server;
    SocketCreate client;
    SocketConnect client, "127.0.0.1", port;
    SocketAccept server, conn;
    SocketReceive conn \Str:=msg \Time:=0.3;
    TPWrite "tries " \Num:=tries;
    SocketClose client;
    SocketReceive conn \Str:=msg \Time:=5;
    TPWrite "not reached";
  ERROR
    IF ERRNO = ERR_SOCK_TIMEOUT THEN
      Incr tries;
      TPWrite "timeout";
      IF tries < 2 RETRY;
      TRYNEXT;
    ELSEIF ERRNO = ERR_SOCK_CLOSED THEN
      TPWrite "closed by the peer";
      SocketClose conn;
      SocketClose server;
      RETURN;
    ENDIF
  ENDPROC
ENDMODULE
