! source: Application manual, Arc and Arc Sensor: seamdata and welddata are the Arc option's data types
! load-error: not supported by this interpreter: seamdata (option Arc)
MODULE CheckOptionArc
  PERS seamdata seam1 := [0.5, 0.5];
  PROC main()
  ENDPROC
ENDMODULE
