within EncDyn.Cipher;
class Context "Cipher context: backend, keys, random state and statistics (ExternalObject)"
  extends ExternalObject;

  impure function constructor "Create the context (key generation, or the key from a secret key file)"
    input String cipherName "Backend name (dyer, plain, paillier) or path to a backend library";
    input Integer lambda "lambda: bits of the secret prime p (dyer), of N (paillier)";
    input Integer rho "rho of Gen (dyer)";
    input Integer rhoPrime "rho' of Gen (dyer); nu = rho' - rho";
    input Real resolution "Encoder resolution Delta > 0";
    input Integer seed "-1: keys and noise from OS entropy; >= 0: reproducible from this seed";
    input Boolean diagnose "Exact overflow diagnosis (test-bed mode)";
    input String keyFile = "" "Secret key file (encdyn cipher keygen); \"\": generate the key from the inputs above";
    input Integer capacity = nLimbs "Limbs available per ciphertext";
    output Context ctx;
  external "C" ctx = encdyn_mo_create(cipherName, lambda, rho, rhoPrime, resolution, seed, diagnose, keyFile,
    capacity)
    annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  end constructor;

  impure function destructor "Free the context"
    input Context ctx;
  external "C" encdyn_mo_free(ctx)
    annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  end destructor;

  annotation (Documentation(info="<html>
<p>One instance of a homomorphic cipher (cipher.h <code>cipher_create</code>): the backend library, the keys,
the seeded or OS-entropy random stream and the per-context statistics. Two contexts never share state.</p>
<p>Declare it as a parameter of the model that computes in ciphertext:</p>
<pre>parameter EncDyn.Cipher.Context ctx =
  EncDyn.Cipher.Context(cipher, lambda, rho, rhoPrime, resolution, seed, diagnose);</pre>
<p>A bad parameter stops the simulation with a message naming it (the library's range check), and so does a
key whose ciphertexts would not fit into <code>nLimbs</code> limbs.</p>
<p><b>Key file.</b> With <code>keyFile</code> set (a secret key file written by
<code>encdyn cipher keygen</code>, mode 0600) the key and its lambda, rho, rhoPrime and resolution come from
the file, the noise from OS entropy; <code>cipherName</code> and <code>resolution</code> must equal the file's
scheme and resolution (else a message naming both), <code>diagnose</code> is used as given and the other inputs are not used. A file that is
missing, readable by others, truncated, tampered with or public stops the simulation with the library's
message naming the file. This is how the key holders of a split system share one key; an evaluator holds a
<a href=\"modelica://EncDyn.Cipher.Evaluator.PublicContext\">PublicContext</a> instead.</p>
<p><b>Called more than once.</b> A tool may construct the object more than once during initialization
(OpenModelica does). Construction is self-contained (the specification forbids relying on other calls), takes
milliseconds, and with <code>seed &gt;= 0</code> yields the same keys and noise stream each time, so the
result does not depend on how often it ran. With <code>seed = -1</code> each construction draws new keys.</p>
<p><b>Backend lookup.</b> A bare name such as <code>dyer</code> is first looked up as
<code>libcipher_dyer.so</code> in the directory of the binary the model was compiled into (an FMU's
<code>binaries/linux64</code>), then by the library (next to <code>libcipher.so</code>, then
<code>ENCDYN_CIPHER_PATH</code>). A name containing '/' is a path to a backend library.</p>
</html>"));
end Context;
