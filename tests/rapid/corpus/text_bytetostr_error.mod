! source: RAPID reference manual, data types, byte: a byte is a value 0 - 255; ByteToStr of 256 is not a byte (the error is this interpreter's choice: the ByteToStr page names none)
! error: ERR_ARGVALERR
MODULE CorpusByteToStrErr
  VAR string s;
  VAR num n := 256;
  PROC main()
    s := ByteToStr(n);
  ENDPROC
ENDMODULE
