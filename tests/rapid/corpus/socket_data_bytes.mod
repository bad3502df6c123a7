! source: RAPID reference manual, SocketSend \Data with \NoOfBytes sends the first bytes of a byte array; SocketReceive \ReadNoOfBytes waits for that many bytes
! sockets: 127.0.0.1:52845
MODULE CorpusSocketBytes
  CONST num port := 52845;
  VAR socketdev server;
  VAR socketdev client;
  VAR socketdev conn;
  VAR byte out{4} := [10, 20, 30, 40];
  VAR byte inp{4};
  VAR num n;
  PROC main()
    SocketCreate server;
    SocketBind server, "127.0.0.1", port;
    SocketListen server;
    SocketCreate client;
    SocketConnect client, "127.0.0.1", port;
    SocketAccept server, conn;
    SocketSend client \Data:=out \NoOfBytes:=3;
    SocketReceive conn \Data:=inp \ReadNoOfBytes:=3 \NoRecBytes:=n;
    TPWrite "received " \Num:=n;
    TPWrite "sum " \Num:=inp{1} + inp{2} + inp{3};
    TPWrite "untouched " \Num:=inp{4};
    SocketClose conn;
    SocketClose client;
    SocketClose server;
  ENDPROC
ENDMODULE
