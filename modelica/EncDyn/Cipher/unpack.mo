within EncDyn.Cipher;
pure function unpack "Wire form received from another FMU back to a ciphertext"
  input Context ctx;
  input Integer w[:] "Wire array (the FMU's name[1]..name[n])";
  output Integer c[nLimbs] "Ciphertext";
external "C" encdyn_mo_unpack(ctx, w, size(w, 1), c, size(c, 1))
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_unpack: checks the header (magic, scheme and the key fingerprint of <code>ctx</code>: a ciphertext of
another key stops the simulation), the lengths, that limbs past the ciphertext are zero and that the value is
below the modulus.</p>
<p>Pure, as <a href=\"modelica://EncDyn.Cipher.pack\">pack</a>.</p>
</html>"));
end unpack;
