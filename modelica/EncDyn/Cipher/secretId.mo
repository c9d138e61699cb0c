within EncDyn.Cipher;
pure function secretId "First 32 bits of the secret id of the context's key, as a signed Integer"
  input Context ctx;
  output Integer id "The first 8 hex digits of the secret id, as a 32-bit two's complement Integer; 0 without a secret";
external "C" id = encdyn_mo_secret_id(ctx)
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_secret_id: a hash of the key id and the secret values. Two key holders whose public parts agree
(one key id) but whose secrets differ show different ones; the split key holders output its first 32 bits as
<code>secretId</code>, which a master compares among the key holders of one system. Pure: the id never
changes.</p>
</html>"));
end secretId;
