within EncDyn;
package UsersGuide "User's Guide"
  annotation (Documentation(info="<html>
<p>EncDyn lets a model compute with encrypted numbers: parameters, states, gains and sensor signals are
encrypted with a homomorphic cipher, combined with additions and multiplications in ciphertext, and
decrypted where a plaintext result is needed. The cipher (Dyer's somewhat homomorphic scheme, a plaintext
control scheme and Paillier) lives in the EncDyn C library; this package calls it through
<a href=\"modelica://EncDyn.Cipher\">EncDyn.Cipher</a>.</p>
<ul>
<li><a href=\"modelica://EncDyn.UsersGuide.OwnModels\">OwnModels</a>: using EncDyn.Cipher in your model.</li>
<li><a href=\"modelica://EncDyn.UsersGuide.Timing\">Timing</a>: sampling and the FMU contract.</li>
<li><a href=\"modelica://EncDyn.Split\">EncDyn.Split</a>: split-key systems, where only the plants hold the key and an
evaluator computes on ciphertexts with the public key file
(<a href=\"modelica://EncDyn.Cipher.Evaluator\">EncDyn.Cipher.Evaluator</a>).</li>
<li><a href=\"modelica://EncDyn.UsersGuide.Export\">Export</a>: building the FMUs with OpenModelica.</li>
<li><a href=\"modelica://EncDyn.UsersGuide.Limits\">Limits</a>: key sizes, tools, what is tested.</li>
</ul>
</html>"));
end UsersGuide;
