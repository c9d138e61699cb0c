within EncDyn.Cipher;
partial block PartialCipherParameters "Cipher parameters and diagnostics outputs of every model that holds the secret key"
  parameter String cipher = "dyer" "Backend name (dyer, plain, paillier) or path to a backend library";
  parameter Integer lambda = 256 "lambda: bits of the secret prime p";
  parameter Integer rho = 1 "rho";
  parameter Integer rhoPrime = 36 "rho'; nu = rho' - rho";
  parameter Real resolution = 0.005 "Encoder resolution Delta";
  parameter Integer seed = -1 ">= 0: reproducible keys and noise from this seed; -1: OS entropy";
  parameter Boolean diagnose = true "Exact overflow diagnosis (test-bed mode)";
  output Integer overflowPlaintext(start=0, fixed=true) "Decryptions that crossed the plaintext bound (cumulative)";
  output Integer overflowNoise(start=0, fixed=true) "Decryptions that crossed the noise bound (cumulative)";
  output Integer overflowEvents(start=0, fixed=true) "overflowPlaintext + overflowNoise";
  output Integer maxPlaintextBits(start=0, fixed=true) "Largest plaintext magnitude seen, in bits";
  output Integer maxNoiseBits(start=0, fixed=true) "Largest noise magnitude seen at decryption, in bits";
  output Integer unclassifiedDecryptions(start=0, fixed=true) "Decryptions not checked for overflow (verdict unknown: diagnose = false, or a plaintext past its shadow) (cumulative)";
  annotation (Documentation(info="<html>
<p>The cipher parameters of the FMU contract and the six diagnostics outputs, shared by the models that
encrypt and decrypt: the monolithic encrypted models (<a href=\"modelica://EncDyn.Cipher.PartialEncrypted\">PartialEncrypted</a>)
and the key holders of a split system (<a href=\"modelica://EncDyn.Cipher.PartialKeyHolder\">PartialKeyHolder</a>).
A model fills the diagnostics with <a href=\"modelica://EncDyn.Cipher.diagnostics\">diagnostics</a>(ctx) in the
when-statement of its ciphertext computation, after it, so they are never one sample late.</p>
</html>"));
end PartialCipherParameters;
