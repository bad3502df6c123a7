! source: public socket programs declare RECORD msg with a rawbytes component (a header and a payload); RAPID overview, records: assigning a record copies its components, so the copy has its own rawbytes
MODULE RecordRawbytes
  RECORD msg
    num id;
    rawbytes data;
  ENDRECORD
  VAR msg a;
  VAR msg b;
  PROC main()
    ClearRawBytes a.data;
    PackRawBytes 7, a.data, 1 \IntX:=USINT;
    a.id := 3;
    b := a;
    PackRawBytes 9, b.data, 2 \IntX:=USINT;
    TPWrite "a " \Num:=RawBytesLen(a.data);
    TPWrite "b " \Num:=RawBytesLen(b.data);
    TPWrite "id " \Num:=b.id;
  ENDPROC
ENDMODULE
