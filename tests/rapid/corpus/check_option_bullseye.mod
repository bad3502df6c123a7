! source: Application manual, BullsEye: be_device is the BullsEye option's data type
! load-error: not supported by this interpreter: be_device (option BullsEye)
MODULE CheckOptionBullseye
  PERS be_device bedev := [1];
  PROC main()
  ENDPROC
ENDMODULE
