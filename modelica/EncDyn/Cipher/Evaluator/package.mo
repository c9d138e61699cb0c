within EncDyn.Cipher;
package Evaluator "Ciphertext operations of a keyless evaluator: a public context from a public key file"
  annotation (Documentation(info="<html>
<p>What a model that must never hold the secret key (the evaluator of a split system, e.g. a controller on an
untrusted host) can use: <a href=\"modelica://EncDyn.Cipher.Evaluator.PublicContext\">PublicContext</a>, made
from a public key file, and <a href=\"modelica://EncDyn.Cipher.Evaluator.add\">add</a>,
<a href=\"modelica://EncDyn.Cipher.Evaluator.sub\">sub</a>,
<a href=\"modelica://EncDyn.Cipher.Evaluator.mul\">mul</a>,
<a href=\"modelica://EncDyn.Cipher.Evaluator.mulInt\">mulInt</a>,
<a href=\"modelica://EncDyn.Cipher.Evaluator.refusedCalls\">refusedCalls</a>,
<a href=\"modelica://EncDyn.Cipher.Evaluator.keyId\">keyId</a> and the wire conversions
<a href=\"modelica://EncDyn.Cipher.Evaluator.unpack\">unpack</a> and
<a href=\"modelica://EncDyn.Cipher.Evaluator.pack\">pack</a> on it. There is no encrypt and no decrypt here, and
the functions of <a href=\"modelica://EncDyn.Cipher\">EncDyn.Cipher</a> that have them take a
<code>Context</code>, which a <code>PublicContext</code> is not: an evaluator model that tried would not
translate.</p>
<p>The functions call the same glue wrappers as their counterparts in EncDyn.Cipher (the C side sees one
context type); only the Modelica type of the context differs.
<a href=\"modelica://EncDyn.Cipher.Evaluator.PartialEvaluator\">PartialEvaluator</a> is the common part of the
evaluator models.</p>
<h4>Purity</h4>
<p>Every function here is <code>pure</code>, unlike the key holder's <code>add</code>, <code>mul</code>, ...: on
a public context they draw no randomness and their results depend on their inputs alone; the statistics they
update are not reported by any model, whose only statistic of a <code>PublicContext</code> is
<code>refusedCalls</code>, which none of these functions can change (none needs the secret key). So an evaluator
may compute its outputs outside a when-clause, as a function of its inputs, and a tool that merges two equal
calls or drops an unused one changes nothing.</p>
</html>"));
end Evaluator;
