MODULE CellMain
  ! A production cell's own main program (hand-written): two FSW welds in turn.
  ! The weld and step-test modules are loaded beside it in the same task; each
  ! keeps its data and routines LOCAL, only its entry routine is global.
  PROC main()
    FswWeld_fig7_constant;
    FswWeld_fig8_steps;
  ENDPROC
ENDMODULE
