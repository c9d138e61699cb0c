within EncDyn.Cipher;
partial block PartialEncrypted "Cipher parameters, the cipher context and the diagnostics outputs of an encrypted model"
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
protected
  parameter Context ctx = Context(cipher, lambda, rho, rhoPrime, resolution, seed, diagnose) "Keys, random state, statistics";
  annotation (Documentation(info="<html>
<p>Common part of every encrypted model: the cipher parameters of the FMU contract, the
<a href=\"modelica://EncDyn.Cipher.Context\">Context</a> built from them, and the six diagnostics outputs.
A model extending this block updates the diagnostics with
<a href=\"modelica://EncDyn.Cipher.diagnostics\">diagnostics</a>(ctx) in the same when-statement, after
its ciphertext computation, so they are never one sample late.</p>
</html>"));
end PartialEncrypted;
