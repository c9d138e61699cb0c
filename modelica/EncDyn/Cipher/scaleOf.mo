within EncDyn.Cipher;
pure function scaleOf "Scale exponent k of a ciphertext (value = m * resolution^k)"
  input Integer c[nLimbs] "Ciphertext";
  output Integer k "Header limb ct[1] of cipher.h";
algorithm
  k := c[2];
  annotation (Documentation(info="<html>
<p>Reads the scale exponent from the ciphertext header (limb 1 of cipher.h, index 2 in Modelica). Pure: no
context, no external call.</p>
</html>"));
end scaleOf;
