within EncDyn.Cipher;
impure function sub "Homomorphic difference a - b (equal scales)"
  input Context ctx;
  input Integer a[nLimbs];
  input Integer b[nLimbs];
  output Integer c[nLimbs] "Enc(a - b)";
external "C" encdyn_mo_sub(ctx, a, b, c, size(c, 1))
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_sub. Both operands must carry the same scale.</p>
<p>Impure: see <a href=\"modelica://EncDyn.Cipher\">EncDyn.Cipher</a> (Purity).</p>
</html>"));
end sub;
