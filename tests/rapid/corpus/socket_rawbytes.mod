! source: RAPID reference manual, PackRawBytes / UnpackRawBytes (\Float4, \IntX:=DINT, \Network) and SocketSend / SocketReceive \RawData
! sockets: 127.0.0.1:52847
MODULE CorpusSocketRawBytes
  CONST num port := 52847;
  VAR socketdev server;
  VAR socketdev client;
  VAR socketdev conn;
  VAR rawbytes out;
  VAR rawbytes inp;
  VAR num x;
  VAR num k;
  PROC main()
    SocketCreate server;
    SocketBind server, "127.0.0.1", port;
    SocketListen server;
    SocketCreate client;
    SocketConnect client, "127.0.0.1", port;
    SocketAccept server, conn;
    ClearRawBytes out;
    PackRawBytes 12.25, out \Network, 1 \Float4;
    PackRawBytes -7, out \Network, RawBytesLen(out) + 1 \IntX:=DINT;
    TPWrite "packed " \Num:=RawBytesLen(out);
    SocketSend client \RawData:=out;
    SocketReceive conn \RawData:=inp \ReadNoOfBytes:=8;
    UnpackRawBytes inp \Network, 1, x \Float4;
    UnpackRawBytes inp \Network, 5, k \IntX:=DINT;
    TPWrite "x=" \Num:=x;
    TPWrite "k=" \Num:=k;
    SocketClose conn;
    SocketClose client;
    SocketClose server;
  ENDPROC
ENDMODULE
