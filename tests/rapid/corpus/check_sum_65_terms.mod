! source: public RAPID programs sum 33 terms in one expression; DESIGN.md, Bounds: an expression may be 64 levels deep (a sum of 65 terms)
MODULE CheckSum65Terms
  VAR num x;
  PROC main()
    x := 1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1;
    TPWrite "sum " \Num:=x;
  ENDPROC
ENDMODULE
