within;
package EncDyn "Encrypted dynamic systems: homomorphic cipher functions, plants, controllers and the FMU contract models"
  annotation (
    version="0.1.0",
    Documentation(info="<html>
<p><b>EncDyn</b> is the Modelica side of the EncDyn test bed for encrypted dynamic systems:
plants and controllers whose sensitive arithmetic runs inside a homomorphic cipher.</p>
<ul>
<li><a href=\"modelica://EncDyn.Cipher\">EncDyn.Cipher</a>: the cipher context (an
<code>ExternalObject</code>) and external C functions over ciphertexts
(<code>Integer[EncDyn.Cipher.nLimbs]</code>), calling the EncDyn cipher library
(<code>libcipher.so</code>, ABI <code>cipher.h</code>).</li>
<li><a href=\"modelica://EncDyn.Plants\">EncDyn.Plants</a>: the Duffing oscillator (plain and encrypted)
and the two teleoperation plants.</li>
<li><a href=\"modelica://EncDyn.Controllers\">EncDyn.Controllers</a>: the teleoperation controller
of eqs. (8)-(9), plain and encrypted.</li>
<li><a href=\"modelica://EncDyn.Split\">EncDyn.Split</a>: split-key encrypted control, key holders at the
plants and keyless evaluators, with ciphertexts as Integer arrays on every wire.</li>
<li><a href=\"modelica://EncDyn.FMUs\">EncDyn.FMUs</a>: the models of the FMU contract, exported by
<code>./build_fmus.sh --exporter omc</code>.</li>
<li><a href=\"modelica://EncDyn.Examples\">EncDyn.Examples</a>: closed-loop systems to simulate in OMEdit.</li>
</ul>
<p>Start with the <a href=\"modelica://EncDyn.UsersGuide\">UsersGuide</a>.</p>
</html>"));
end EncDyn;
