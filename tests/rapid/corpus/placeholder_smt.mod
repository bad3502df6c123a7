! source: RAPID kernel manual, "Placeholders": RobotStudio leaves <SMT> (a statement), <EXP>, <DDN>, <PAR>, <EIT>, <CSE>... where a part is still to be written; controller backups contain them. A program with them loads; a run stops at the first one it reaches
! error: placeholder <SMT> (RobotStudio): not runnable
MODULE PlaceholderSmt
  <DDN>
  VAR num x := 1;
  PROC helper(num a, <PAR>)
    <SMT>
  ENDPROC
  PROC main()
    TPWrite "before";
    IF x = 2 THEN
      x := <EXP>;
      MoveL <ARG>, v100, fine, tool0;
    ENDIF
    IF x = 1 THEN
      TPWrite "then";
    <EIT>
    ENDIF
    TEST x
    CASE 1:
      TPWrite "case 1";
    <CSE>
    ENDTEST
    <SMT>
    TPWrite "after";
  ENDPROC
ENDMODULE
