within EncDyn.Cipher;
partial block PartialKeyHolder "Cipher parameters, key file, context, key id and diagnostics outputs of a key holder of a split system"
  extends PartialCipherParameters(diagnose = false);
  parameter String keyFile = "" "Secret key file (encdyn cipher keygen, mode 0600); empty: derive the key from cipher, lambda, rho, rhoPrime and seed";
  output Integer keyId(start=0, fixed=true) "The first 32 bits of the key id, as a signed Integer";
  output Integer secretId(start=0, fixed=true) "The first 32 bits of the secret id (a hash of the key id and the secret values), as a signed Integer: key holders of one system show the same";
protected
  parameter Context ctx = Context(cipher, lambda, rho, rhoPrime, resolution, seed, diagnose, keyFile) "Keys, random state, statistics";
algorithm
  when initial() then
    keyId := EncDyn.Cipher.keyId(ctx);
    secretId := EncDyn.Cipher.secretId(ctx);
  end when;
  annotation (Documentation(info="<html>
<p>A key holder of a split system (the plant side): it encrypts what the evaluator needs, sends it as wire
arrays (<a href=\"modelica://EncDyn.Cipher.encryptToWire\">encryptToWire</a>) and decrypts what comes back
(<a href=\"modelica://EncDyn.Cipher.decryptFromWire\">decryptFromWire</a>). The key comes from
<code>keyFile</code>, whose scheme and resolution must equal <code>cipher</code> and <code>resolution</code>
(lambda, rho, rhoPrime and seed are then unused; the noise is drawn from OS entropy), or, with
<code>keyFile</code> empty, is derived from the parameters exactly as the monolithic encrypted models derive
theirs, so the same seed gives the same key. The key holders of one system must hold one key: each outputs
the first 32 bits of its key id as <code>keyId</code>, which a master compares with the evaluator's, and of
its secret id as <code>secretId</code>, which a master compares among the key holders (one public part can
carry two secrets). Its <code>diagnose</code> is false unless set: a shadow would carry the plaintext to the
evaluator.</p>
<p>The diagnostics count the decryptions of this key holder: an overflow is found where the key is.</p>
</html>"));
end PartialKeyHolder;
