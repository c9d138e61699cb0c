within EncDyn.Cipher.Evaluator;
partial block PartialEvaluator "Public key file, public context, key id and refused-calls output of a keyless evaluator"
  parameter String publicFile = "" "Public key file KEY.pub (encdyn cipher keygen): the only key material";
  output Integer keyId(start=0, fixed=true) "The first 32 bits of the public file's key id, as a signed Integer";
  output Integer refusedCalls(start=0, fixed=true) "Calls the public context refused (decrypt, encrypt): 0 unless something tried to use a secret the evaluator does not have (cumulative)";
protected
  parameter PublicContext pub = PublicContext(publicFile) "Scheme, modulus, encoding; no secret";
algorithm
  when initial() then
    keyId := EncDyn.Cipher.Evaluator.keyId(pub);
  end when;
  annotation (Documentation(info="<html>
<p>An evaluator of a split system (the untrusted host): it has no key, no seed and no option that needs one,
only <code>publicFile</code>, from which it builds a <a href=\"modelica://EncDyn.Cipher.Evaluator.PublicContext\">PublicContext</a>.
It receives ciphertexts as wire arrays (<a href=\"modelica://EncDyn.Cipher.Evaluator.unpack\">unpack</a>),
computes on them with this package's functions and sends the results
(<a href=\"modelica://EncDyn.Cipher.Evaluator.pack\">pack</a>). While none of its ciphertext inputs holds a
ciphertext yet (<a href=\"modelica://EncDyn.Cipher.received\">received</a>) its outputs stay 0.</p>
<p><code>keyId</code> must equal the key holders'; <code>refusedCalls</code> reads the context's refusals,
which no function this block can call causes, so it stays 0: an audit of the native evaluators, which call
<code>cipher.h</code> directly, needs it, and the Modelica ones report it alike.</p>
</html>"));
end PartialEvaluator;
