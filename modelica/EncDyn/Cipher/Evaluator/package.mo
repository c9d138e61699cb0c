within EncDyn.Cipher;
package Evaluator "Ciphertext operations of a keyless evaluator: a public context from a public key file"
  annotation (Documentation(info="<html>
<p>What a model that must never hold the secret key (the evaluator of a split system, e.g. a controller on an
untrusted host) can use: <a href=\"modelica://EncDyn.Cipher.Evaluator.PublicContext\">PublicContext</a>, made
from a public key file, and <a href=\"modelica://EncDyn.Cipher.Evaluator.add\">add</a>,
<a href=\"modelica://EncDyn.Cipher.Evaluator.sub\">sub</a>,
<a href=\"modelica://EncDyn.Cipher.Evaluator.mul\">mul</a>,
<a href=\"modelica://EncDyn.Cipher.Evaluator.mulInt\">mulInt</a>,
<a href=\"modelica://EncDyn.Cipher.Evaluator.stat\">stat</a> and the wire conversions
<a href=\"modelica://EncDyn.Cipher.Evaluator.unpack\">unpack</a> and
<a href=\"modelica://EncDyn.Cipher.Evaluator.pack\">pack</a> on it. There is no encrypt and no decrypt here, and
the functions of <a href=\"modelica://EncDyn.Cipher\">EncDyn.Cipher</a> that have them take a
<code>Context</code>, which a <code>PublicContext</code> is not: an evaluator model that tried would not
translate.</p>
<p>The functions call the same glue wrappers as their counterparts in EncDyn.Cipher (the C side sees one
context type); only the Modelica type of the context differs.</p>
</html>"));
end Evaluator;
