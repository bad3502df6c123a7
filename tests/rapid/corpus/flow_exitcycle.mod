! source: RAPID reference, ExitCycle: breaks the current cycle and moves the program pointer to the first instruction of main (the next cycle); this interpreter runs one cycle, so the run ends there as a completed cycle, and the routine left runs its UNDO handler (RAPID overview, UNDO: the program pointer moved out of a routine)
MODULE FlowExitcycle
  VAR num cycles := 0;
  PROC Work()
    TPWrite "work";
    ExitCycle;
    TPWrite "not reached";
  UNDO
    TPWrite "undo work";
  ENDPROC
  PROC main()
    cycles := cycles + 1;
    TPWrite "cycle " \Num:=cycles;
    Work;
    TPWrite "not reached either";
  ENDPROC
ENDMODULE
