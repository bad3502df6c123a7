! source: RAPID reference manual, Functions, ByteToStr: the example converts data1 := 122 to "122", \Hex "7A", \Okt "172", \Bin "01111010", \Char "z"; the result table gives the lengths (Hex 2, Okt 3, Bin 8 characters)
MODULE CorpusByteToStr
  VAR string con_data_buffer{5};
  VAR byte data1 := 122;
  PROC main()
    con_data_buffer{1} := ByteToStr(data1);
    con_data_buffer{2} := ByteToStr(data1\Hex);
    con_data_buffer{3} := ByteToStr(data1\Okt);
    con_data_buffer{4} := ByteToStr(data1\Bin);
    con_data_buffer{5} := ByteToStr(data1\Char);
    FOR i FROM 1 TO 5 DO
      TPWrite con_data_buffer{i};
    ENDFOR
    TPWrite ByteToStr(0) + " " + ByteToStr(0\Hex) + " " + ByteToStr(0\Okt) + " " + ByteToStr(0\Bin);
    TPWrite ByteToStr(255) + " " + ByteToStr(255\Hex) + " " + ByteToStr(255\Okt) + " " + ByteToStr(255\Bin);
  ENDPROC
ENDMODULE
