within EncDyn.Cipher.Evaluator;
pure function unpack "Wire form received from a key holder back to a ciphertext, on a public context"
  input PublicContext pub;
  input Integer w[:] "Wire array (the FMU's name[1]..name[n])";
  output Integer c[EncDyn.Cipher.nLimbs] "Ciphertext";
external "C" encdyn_mo_unpack(pub, w, size(w, 1), c, size(c, 1))
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_unpack, as <a href=\"modelica://EncDyn.Cipher.unpack\">EncDyn.Cipher.unpack</a>: a ciphertext of
another key than the public file's stops the simulation. Pure for the same reason.</p>
</html>"));
end unpack;
