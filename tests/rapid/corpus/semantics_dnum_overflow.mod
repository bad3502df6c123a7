! source: RAPID reference, dnum and errnum ERR_NUMOVERFLOW: a dnum result beyond the float64 range is a numeric overflow an ERROR handler sees (never an infinite value)
MODULE SemanticsDnumOverflow
  VAR dnum d := 1E308;
  PROC main()
    d := d * 10;
    TPWrite "not reached";
  ERROR
    IF ERRNO = ERR_NUMOVERFLOW TPWrite "overflow";
    RETURN;
  ENDPROC
ENDMODULE
