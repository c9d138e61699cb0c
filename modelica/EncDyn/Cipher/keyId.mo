within EncDyn.Cipher;
pure function keyId "First 32 bits of the key id of the context's key, as a signed Integer"
  input Context ctx;
  output Integer id "The first 8 hex digits of the key id, as a 32-bit two's complement Integer";
external "C" id = encdyn_mo_key_id(ctx)
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_key_id: the key id (a hash of the public part of the key, shown by <code>encdyn cipher info</code>)
names a key; a secret key file, its public file and every context made from either have the same one. The
split models output its first 32 bits as <code>keyId</code>, so that a master can check that the key holders
and the evaluator of one system hold the same key. Pure: the id never changes.</p>
</html>"));
end keyId;
