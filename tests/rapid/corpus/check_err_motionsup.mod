! source: RAPID reference, errnum (RobotWare 6): ERR_MOTIONSUP is not in the list of predefined errnums; public programs declare it themselves (CONST errnum ERR_MOTIONSUP := ...), which must load
MODULE CheckErrMotionsup
  CONST errnum ERR_MOTIONSUP := 1;
  PROC main()
    TPWrite "own " \Num:=ERR_MOTIONSUP;
  ENDPROC
ENDMODULE
