! source: Application manual, Externally Guided Motion: egmident and egm_minmax are the option's data types, not the base system's
! load-error: not supported by this interpreter: egm_minmax (option Externally Guided Motion)
MODULE CheckOptionEgm
  VAR egm_minmax minmax := [-1, 1];
  PROC main()
  ENDPROC
ENDMODULE
