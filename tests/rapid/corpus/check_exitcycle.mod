! source: RAPID reference, ExitCycle: breaks the current cycle and starts the next from main; this interpreter runs one cycle and refuses it by name (never "unknown procedure")
! load-error: not supported by this interpreter: ExitCycle
MODULE CheckExitcycle
  PROC main()
    ExitCycle;
  ENDPROC
ENDMODULE
