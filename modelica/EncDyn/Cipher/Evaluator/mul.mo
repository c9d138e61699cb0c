within EncDyn.Cipher.Evaluator;
pure function mul "Homomorphic product a * b (scales add), on a public context"
  input PublicContext pub;
  input Integer a[EncDyn.Cipher.nLimbs];
  input Integer b[EncDyn.Cipher.nLimbs];
  output Integer c[EncDyn.Cipher.nLimbs] "Enc(a * b)";
external "C" encdyn_mo_mul(pub, a, b, c, size(c, 1))
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_mul on the evaluator's context, as <a href=\"modelica://EncDyn.Cipher.mul\">EncDyn.Cipher.mul</a> on a key
holder's. The scale of the result is the sum of the scales.</p>
<p>Pure, unlike its key-holder counterpart: see <a href=\"modelica://EncDyn.Cipher.Evaluator\">Evaluator</a> (Purity).</p>
</html>"));
end mul;
