within EncDyn.Cipher;
impure function decrypt "Decrypt and decode with the ciphertext's own scale, with the verdict of the diagnosis"
  input Context ctx;
  input Integer c[nLimbs] "Ciphertext";
  output Real x "m * resolution^k";
  output Integer verdict "VERDICT_EXACT, VERDICT_PLAINTEXT_OVERFLOW, VERDICT_NOISE_OVERFLOW or VERDICT_UNKNOWN";
external "C" x = encdyn_mo_decrypt(ctx, c, size(c, 1), verdict)
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_decrypt. In diagnosis mode every decryption is classified exactly and counted in the context statistics (STAT_EXACT, STAT_PLAINTEXT_OVERFLOWS, STAT_NOISE_OVERFLOWS, STAT_MAX_NOISE_BITS).</p>
<p>Impure: see <a href=\"modelica://EncDyn.Cipher\">EncDyn.Cipher</a> (Purity).</p>
</html>"));
end decrypt;
