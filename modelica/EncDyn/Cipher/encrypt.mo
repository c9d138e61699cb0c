within EncDyn.Cipher;
impure function encrypt "Encode x at scale k (m = round(x / resolution^k)) and encrypt"
  input Context ctx;
  input Real x "Plaintext value";
  input Integer scale(min=0) "Scale exponent k";
  output Integer c[nLimbs] "Ciphertext";
external "C" encdyn_mo_encrypt(ctx, x, scale, c, size(c, 1))
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_encrypt: m = round(x / resolution^scale), ties away from zero, then encryption with fresh noise. A constant added to a product is encrypted at the scale of that product.</p>
<p>Impure: see <a href=\"modelica://EncDyn.Cipher\">EncDyn.Cipher</a> (Purity).</p>
</html>"));
end encrypt;
