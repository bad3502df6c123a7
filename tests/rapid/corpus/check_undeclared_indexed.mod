! source: fswgen check --help and the RAPID overview (data must be declared): an undeclared name indexed like an array is reported as undeclared, not as "indexing a value that is not an array"
! load-error: undeclared identifier 'targets'
MODULE CheckUndeclaredIndexed
  VAR num n;
  PROC main()
    n := targets{2} + 1;
  ENDPROC
ENDMODULE
