within EncDyn.Cipher;
partial block PartialEncrypted "Cipher parameters, the cipher context and the diagnostics outputs of an encrypted model"
  extends PartialCipherParameters;
protected
  parameter Context ctx = Context(cipher, lambda, rho, rhoPrime, resolution, seed, diagnose) "Keys, random state, statistics";
  annotation (Documentation(info="<html>
<p>Common part of every encrypted model: the cipher parameters of the FMU contract and the six diagnostics
outputs (<a href=\"modelica://EncDyn.Cipher.PartialCipherParameters\">PartialCipherParameters</a>) and the
<a href=\"modelica://EncDyn.Cipher.Context\">Context</a> built from them.
A model extending this block updates the diagnostics with
<a href=\"modelica://EncDyn.Cipher.diagnostics\">diagnostics</a>(ctx) in the same when-statement, after
its ciphertext computation, so they are never one sample late.</p>
</html>"));
end PartialEncrypted;
