! source: RAPID reference, errnum: ERR_NUMOVERFLOW, numeric overflow; a num (float32) result beyond 3.40282E+38 stops the run with it, in the interpreter's own words
! error: ERR_NUMOVERFLOW: the result is out of the num range
MODULE SemanticsNumoverflow
  VAR num x := 1E38;
  PROC main()
    TPWrite "before";
    x := x * 10;
    TPWrite "after";
  ENDPROC
ENDMODULE
