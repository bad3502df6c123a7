! source: RAPID reference, SingArea (RobotWare 6): SingArea [\Wrist] | [\LockAxis4] | [\Off]; recorded only (the kinematic stand-in has no singularities)
MODULE CheckSingareaLockaxis4
  PROC main()
    SingArea \LockAxis4;
    SingArea \Off;
    TPWrite "ok";
  ENDPROC
ENDMODULE
