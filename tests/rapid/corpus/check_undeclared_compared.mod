! source: fswgen check --help and the RAPID overview (data must be declared): a name that is no data is read as a signal's value (a num); compared with a bool it cannot be one, so it is reported as undeclared, not as "cannot compare num = bool"
! load-error: undeclared identifier 'gripOpen'
MODULE CheckUndeclaredCompared
  PROC main()
    IF gripOpen = TRUE THEN
      TPWrite "open";
    ENDIF
  ENDPROC
ENDMODULE
