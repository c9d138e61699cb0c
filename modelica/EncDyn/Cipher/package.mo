within EncDyn;
package Cipher "Homomorphic cipher context and operations on ciphertexts (external C, EncDyn cipher library)"
  constant Integer nLimbs = 517
    "Limbs of every ciphertext array: 4 header + 256 value + 1 + 256 shadow limbs, i.e. a ciphertext modulus of up to 8192 bits";

  constant Integer STAT_ENCRYPTIONS = 0 "stat(): encryptions (cipher.h CIPHER_STAT_ENCRYPTIONS)";
  constant Integer STAT_DECRYPTIONS = 1 "stat(): decryptions (CIPHER_STAT_DECRYPTIONS)";
  constant Integer STAT_ADDITIONS = 2 "stat(): additions and subtractions (CIPHER_STAT_ADDITIONS)";
  constant Integer STAT_MULTIPLICATIONS = 3 "stat(): ciphertext products (CIPHER_STAT_MULTIPLICATIONS)";
  constant Integer STAT_INT_MULTIPLICATIONS = 4 "stat(): products by an integer (CIPHER_STAT_INT_MULTIPLICATIONS)";
  constant Integer STAT_EXACT = 5 "stat(): decryptions classified exact (CIPHER_STAT_EXACT)";
  constant Integer STAT_PLAINTEXT_OVERFLOWS = 6 "stat(): plaintext overflows, |m| >= kappa/2 (CIPHER_STAT_PLAINTEXT_OVERFLOWS)";
  constant Integer STAT_NOISE_OVERFLOWS = 7 "stat(): noise overflows (CIPHER_STAT_NOISE_OVERFLOWS)";
  constant Integer STAT_MAX_PLAINTEXT_BITS = 8 "stat(): largest |m| seen, in bits (CIPHER_STAT_MAX_PLAINTEXT_BITS)";
  constant Integer STAT_MAX_NOISE_BITS = 9 "stat(): largest noise seen at decryption, in bits (CIPHER_STAT_MAX_NOISE_BITS)";
  constant Integer STAT_UNCLASSIFIED = 10 "stat(): decryptions with verdict unknown (CIPHER_STAT_UNCLASSIFIED)";
  constant Integer STAT_REFUSED = 11 "stat(): calls a public context refused, needing the secret key (CIPHER_STAT_REFUSED)";
  constant Integer STAT_MIN_PRECISION_BITS = 12 "stat(): approximate schemes (seal-ckks): fewest bits of precision seen, 0 before any (CIPHER_STAT_MIN_PRECISION_BITS)";

  constant Integer VERDICT_EXACT = 0 "decrypt() verdict: the true value (CIPHER_VERDICT_EXACT)";
  constant Integer VERDICT_PLAINTEXT_OVERFLOW = 1 "decrypt() verdict: plaintext bound crossed (CIPHER_VERDICT_PLAINTEXT_OVERFLOW)";
  constant Integer VERDICT_NOISE_OVERFLOW = 2 "decrypt() verdict: noise bound crossed (CIPHER_VERDICT_NOISE_OVERFLOW)";
  constant Integer VERDICT_UNKNOWN = 3 "decrypt() verdict: not classified: diagnosis off, or the plaintext outgrew the shadow (CIPHER_VERDICT_UNKNOWN)";

  annotation (Documentation(info="<html>
<p>Encrypted arithmetic for Modelica models, through the EncDyn cipher library
(<code>libcipher.so</code>, C ABI <code>cipher.h</code>) and the glue header
<code>Resources/Include/encdyn_modelica.h</code>.</p>
<h4>Objects</h4>
<ul>
<li><a href=\"modelica://EncDyn.Cipher.Context\">Context</a>: an <code>ExternalObject</code> holding the
backend, the keys, the random state and the statistics of one cipher instance. Build it as a parameter:
<code>parameter EncDyn.Cipher.Context ctx = EncDyn.Cipher.Context(cipher, lambda, rho, rhoPrime, resolution, seed, diagnose);</code>.</li>
<li>A ciphertext is <code>Integer c[EncDyn.Cipher.nLimbs]</code>: 32-bit limbs in the layout documented in
<code>cipher.h</code> (header with scheme, scale exponent k, length and flags; value; shadow plaintext in
diagnosis mode). Modelica code never computes with the limbs; it only passes them to these functions.</li>
</ul>
<h4>Functions</h4>
<p><a href=\"modelica://EncDyn.Cipher.encrypt\">encrypt</a>(ctx, x, scale),
<a href=\"modelica://EncDyn.Cipher.decrypt\">decrypt</a>(ctx, c),
<a href=\"modelica://EncDyn.Cipher.add\">add</a>, <a href=\"modelica://EncDyn.Cipher.sub\">sub</a>,
<a href=\"modelica://EncDyn.Cipher.mul\">mul</a> (scales add),
<a href=\"modelica://EncDyn.Cipher.mulInt\">mulInt</a> (scale unchanged),
<a href=\"modelica://EncDyn.Cipher.stat\">stat</a>(ctx, which) with the <code>STAT_*</code> constants of this
package, and the pure helper <a href=\"modelica://EncDyn.Cipher.scaleOf\">scaleOf</a>(c).</p>
<h4>Size</h4>
<p><code>nLimbs</code> = 517 holds a ciphertext whose modulus has up to 8192 bits (V = 256 value limbs, layout
4 + V + 1 + V). For <code>dyer</code> the modulus N = p q has about lambda^2/rhoPrime bits
(lambda = 256, rhoPrime = 36: about 1820 bits; lambda = 128, rhoPrime = 32: 512 bits); for
<code>paillier</code> the modulus is N^2, so N up to 4096 bits. The constructor refuses a key that needs more
limbs, naming lambda and rhoPrime; every operation is also checked by the library (CIPHER_E_BUFFER).</p>
<h4>Purity</h4>
<p>Every function that takes a <code>Context</code> is declared <code>impure</code>: the Modelica
specification (section 12.3) calls a function pure only if its outputs alone influence the simulation result,
and each of these updates the context's statistics (operation counts, largest plaintext seen, overflow
verdicts), which the diagnostics outputs of the encrypted models report; encryption and key generation also
draw randomness. Impure functions are called only from when-clauses, initial algorithms and other impure
functions, so no tool evaluates them at translation time or removes or merges calls.
<code>scaleOf</code> reads a header limb and is <code>pure</code>.</p>
</html>"));
end Cipher;
