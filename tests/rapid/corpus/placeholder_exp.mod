! source: RAPID kernel manual, "Placeholders": <EXP> stands for an expression still to be written; evaluating it stops the run
! error: placeholder <EXP> (RobotStudio): not runnable
MODULE PlaceholderExp
  VAR num x := 1;
  PROC main()
    TPWrite "before";
    x := x + <EXP>;
    TPWrite "after";
  ENDPROC
ENDMODULE
