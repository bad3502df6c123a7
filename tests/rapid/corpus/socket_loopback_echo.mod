! source: RAPID reference manual, SocketCreate / SocketBind / SocketListen / SocketAccept / SocketConnect / SocketSend / SocketReceive / SocketClose and SocketGetStatus (SOCKET_CREATED, SOCKET_BOUND, SOCKET_LISTENING, SOCKET_CONNECTED, SOCKET_CLOSED)
! sockets: 127.0.0.1:52841
MODULE CorpusSocketEcho
  CONST num port := 52841;
  VAR socketdev server;
  VAR socketdev client;
  VAR socketdev conn;
  VAR string msg;
  VAR string peer;
  VAR num n;
  PROC main()
    SocketCreate server;
    IF SocketGetStatus(server) = SOCKET_CREATED TPWrite "created";
    SocketBind server, "127.0.0.1", port;
    IF SocketGetStatus(server) = SOCKET_BOUND TPWrite "bound";
    SocketListen server;
    IF SocketGetStatus(server) = SOCKET_LISTENING TPWrite "listening";
    SocketCreate client;
    SocketConnect client, "127.0.0.1", port \Time:=5;
    SocketAccept server, conn \ClientAddress:=peer \Time:=5;
    IF SocketGetStatus(conn) = SOCKET_CONNECTED TPWrite "connected from " + peer;
    SocketSend client \Str:="ping";
    SocketReceive conn \Str:=msg \NoRecBytes:=n \Time:=5;
    TPWrite "server got " + msg + " (" + NumToStr(n, 0) + " bytes)";
    SocketSend conn \Str:="pong " + msg;
    SocketReceive client \Str:=msg \Time:=5;
    TPWrite "client got " + msg;
    SocketClose conn;
    SocketClose client;
    SocketClose server;
    IF SocketGetStatus(server) = SOCKET_CLOSED TPWrite "closed";
  ENDPROC
ENDMODULE
