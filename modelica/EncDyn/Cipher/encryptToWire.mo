within EncDyn.Cipher;
impure function encryptToWire "Encode and encrypt x at scale k and pack it for an FMU boundary"
  input Context ctx;
  input Real x "Plaintext value";
  input Integer scale(min=0) "Scale exponent k";
  input Integer wireLimbs "Length of the wire array";
  output Integer w[wireLimbs] "pack(ctx, encrypt(ctx, x, scale), wireLimbs)";
algorithm
  w := pack(ctx, encrypt(ctx, x, scale), wireLimbs);
  annotation (Documentation(info="<html>
<p>What a key holder sends: a fresh <a href=\"modelica://EncDyn.Cipher.encrypt\">encrypt</a>ion, in the wire
form of <a href=\"modelica://EncDyn.Cipher.pack\">pack</a>. Impure: it encrypts.</p>
</html>"));
end encryptToWire;
