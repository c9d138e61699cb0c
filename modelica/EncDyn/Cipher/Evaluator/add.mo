within EncDyn.Cipher.Evaluator;
pure function add "Homomorphic sum a + b (equal scales), on a public context"
  input PublicContext pub;
  input Integer a[EncDyn.Cipher.nLimbs];
  input Integer b[EncDyn.Cipher.nLimbs];
  output Integer c[EncDyn.Cipher.nLimbs] "Enc(a + b)";
external "C" encdyn_mo_add(pub, a, b, c, size(c, 1))
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_add on the evaluator's context, as <a href=\"modelica://EncDyn.Cipher.add\">EncDyn.Cipher.add</a> on a key
holder's. Both operands must carry the same scale.</p>
<p>Pure, unlike its key-holder counterpart: see <a href=\"modelica://EncDyn.Cipher.Evaluator\">Evaluator</a> (Purity).</p>
</html>"));
end add;
