within EncDyn.Cipher.Evaluator;
pure function pack "Ciphertext to its wire form, on a public context"
  input PublicContext pub;
  input Integer c[EncDyn.Cipher.nLimbs] "Ciphertext";
  input Integer wireLimbs "Length of the wire array (the FMU's name[1]..name[wireLimbs])";
  output Integer w[wireLimbs] "Header, used value limbs, the shadow only if c carries one, then zeros";
external "C" encdyn_mo_pack(pub, c, size(c, 1), w, size(w, 1))
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_pack, as <a href=\"modelica://EncDyn.Cipher.pack\">EncDyn.Cipher.pack</a> on a key holder's context.
Pure for the same reason.</p>
</html>"));
end pack;
