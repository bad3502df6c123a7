! source: RAPID reference, ClkRead: ClkRead (Clock [\HighRes]); \HighRes reads the clock with a finer resolution than the default 0.001 s (here the simulated clock's 1 microsecond)
MODULE CheckClkreadHighres
  VAR clock c;
  PROC main()
    ClkReset c;
    ClkStart c;
    WaitTime 0.0123456;
    ClkStop c;
    TPWrite "ms " \Num:=ClkRead(c);
    TPWrite "us " \Num:=ClkRead(c \HighRes) * 1000000;
  ENDPROC
ENDMODULE
