within EncDyn.Cipher;
pure function pack "Ciphertext to its wire form: the Integer array that crosses an FMU boundary"
  input Context ctx;
  input Integer c[nLimbs] "Ciphertext";
  input Integer wireLimbs "Length of the wire array (the FMU's name[1]..name[wireLimbs])";
  output Integer w[wireLimbs] "Header, used value limbs, the shadow only if c carries one, then zeros";
external "C" encdyn_mo_pack(ctx, c, size(c, 1), w, size(w, 1))
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_pack: the header, the used value limbs and, only for a diagnostic ciphertext (test-bed mode), its
shadow, then zeros up to <code>wireLimbs</code>. A shadow that does not fit is dropped and the ciphertext sent
as saturated (its decryption is then unclassified). A ciphertext of a foreign key, or whose value does not fit
<code>wireLimbs</code>, stops the simulation with the library's message.</p>
<p>Pure: it only checks and copies limbs (no randomness, no statistic changes), so its output depends on its
inputs alone; see <a href=\"modelica://EncDyn.Cipher\">EncDyn.Cipher</a> (Purity).</p>
</html>"));
end pack;
