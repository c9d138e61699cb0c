within EncDyn.Split;
partial block PartialTeleopWire "Length of the ciphertext variables of the split teleoperation"
protected
  constant Integer wireLimbs = 22
    "Integers of every ciphertext variable (name[1]..name[22]): 4 header + 16 value limbs at lambda = 128, rhoPrime = 32, and room for a small shadow";
  annotation (Documentation(info="<html>
<p>Extended by the three models of the split teleoperation, so that their ciphertext variables have one
length, that of the native FMUs (<code>wireLimbs</code> there). A key whose ciphertexts need more stops the
simulation at the first <a href=\"modelica://EncDyn.Cipher.pack\">pack</a>.</p>
</html>"));
end PartialTeleopWire;
