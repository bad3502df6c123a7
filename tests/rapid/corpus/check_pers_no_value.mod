! source: RAPID overview, data declarations: data declared without an initial value get the default of their type (num 0, bool FALSE, string empty, records component-wise); RobotWare loads a PERS without a value (irc5)
MODULE CheckPersNoValue
  PERS num count;
  PERS bool done;
  PERS string label;
  PERS pos where;
  PROC main()
    TPWrite "count " \Num:=count;
    TPWrite "done " \Bool:=done;
    TPWrite "label [" + label + "]";
    TPWrite "where " \Pos:=where;
    count := count + 1;
    TPWrite "count " \Num:=count;
  ENDPROC
ENDMODULE
