within EncDyn.Cipher.Evaluator;
pure function keyId "First 32 bits of the key id of the public file, as a signed Integer"
  input PublicContext pub;
  output Integer id "The first 8 hex digits of the key id, as a 32-bit two's complement Integer";
external "C" id = encdyn_mo_key_id(pub)
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_key_id, as <a href=\"modelica://EncDyn.Cipher.keyId\">EncDyn.Cipher.keyId</a>: equal to the key holders'
when the public file belongs to their key.</p>
</html>"));
end keyId;
