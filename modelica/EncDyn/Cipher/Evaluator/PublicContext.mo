within EncDyn.Cipher.Evaluator;
class PublicContext "Public cipher context of an evaluator: the public key file only, no secret (ExternalObject)"
  extends ExternalObject;

  impure function constructor "Load the public key file"
    input String publicFile "Public key file (KEY.pub of encdyn cipher keygen)";
    input Integer capacity = EncDyn.Cipher.nLimbs "Limbs available per ciphertext";
    output PublicContext pub;
  external "C" pub = encdyn_mo_public(publicFile, capacity)
    annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  end constructor;

  impure function destructor "Free the context"
    input PublicContext pub;
  external "C" encdyn_mo_free(pub)
    annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  end destructor;

  annotation (Documentation(info="<html>
<p>The context of a keyless evaluator (cipher.h <code>cipher_key_load_file</code> with
<code>CIPHER_KEY_PUBLIC</code>): the scheme, the modulus N and the encoding (resolution) from a public key file,
and no secret. It adds, subtracts and multiplies ciphertexts of the key holders of the same key; the library
refuses a decryption, and Dyer's encryption, with <code>CIPHER_E_KEY</code> and counts the refusal
(<code>STAT_REFUSED</code>). It is a type of its own, not a <a href=\"modelica://EncDyn.Cipher.Context\">Context</a>,
so a model holding only a <code>PublicContext</code> cannot call
<a href=\"modelica://EncDyn.Cipher.encrypt\">encrypt</a> or <a href=\"modelica://EncDyn.Cipher.decrypt\">decrypt</a>
at all: the translator rejects the call.</p>
<pre>parameter EncDyn.Cipher.Evaluator.PublicContext pub =
  EncDyn.Cipher.Evaluator.PublicContext(publicFile);</pre>
<p>A missing, truncated, tampered or secret file stops the simulation with the library's message naming the
file. Shadows of diagnostic ciphertexts (test-bed mode) are carried through the operations, so the key holder
that decrypts still classifies its decryptions exactly; ciphertexts without a shadow give results without one.
Construction reads a file and generates nothing, so it gives the same context however often a tool runs it.</p>
</html>"));
end PublicContext;
