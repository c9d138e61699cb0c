within EncDyn.Cipher;
impure function mulInt "Product of a ciphertext and a plaintext integer (scale unchanged)"
  input Context ctx;
  input Integer a[nLimbs];
  input Integer v "Plaintext integer factor";
  output Integer c[nLimbs] "Enc(v * a)";
external "C" encdyn_mo_mul_int(ctx, a, v, c, size(c, 1))
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_mul_int: the scale of the result is the scale of a.</p>
<p>Impure: see <a href=\"modelica://EncDyn.Cipher\">EncDyn.Cipher</a> (Purity).</p>
</html>"));
end mulInt;
