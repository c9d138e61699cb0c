within EncDyn.Cipher.Evaluator;
pure function mulInt "Product of a ciphertext and a plaintext integer (scale unchanged), on a public context"
  input PublicContext pub;
  input Integer a[EncDyn.Cipher.nLimbs];
  input Integer v "Plaintext integer factor";
  output Integer c[EncDyn.Cipher.nLimbs] "Enc(v * a)";
external "C" encdyn_mo_mul_int(pub, a, v, c, size(c, 1))
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_mul_int on the evaluator's context, as <a href=\"modelica://EncDyn.Cipher.mulInt\">EncDyn.Cipher.mulInt</a>.</p>
<p>Pure, unlike its key-holder counterpart: see <a href=\"modelica://EncDyn.Cipher.Evaluator\">Evaluator</a> (Purity).</p>
</html>"));
end mulInt;
