within EncDyn.Cipher;
impure function mul "Homomorphic product a * b (scales add)"
  input Context ctx;
  input Integer a[nLimbs];
  input Integer b[nLimbs];
  output Integer c[nLimbs] "Enc(a * b)";
external "C" encdyn_mo_mul(ctx, a, b, c, size(c, 1))
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_mul: ciphertext times ciphertext; the scale of the result is the sum of the scales.</p>
<p>Impure: see <a href=\"modelica://EncDyn.Cipher\">EncDyn.Cipher</a> (Purity).</p>
</html>"));
end mul;
