within EncDyn;
package Split "Split-key encrypted control: key holders at the plants, a keyless evaluator between them, ciphertexts on every wire"
  annotation (Documentation(info="<html>
<p>The split systems of the FMU contract: the same equations as the monolithic encrypted models, with the
secret key only at the plants. A <b>key holder</b> encrypts the plant's signals (at every sample) and the
gains (once, at initialization, into calculated parameters the evaluator takes as parameters), sends them as
ciphertext variables, and decrypts what the <b>evaluator</b> returns; the evaluator computes on ciphertexts
with only the public key file.</p>
<table border=\"1\" cellspacing=\"0\" cellpadding=\"2\">
<tr><th>model</th><th>role</th></tr>
<tr><td><a href=\"modelica://EncDyn.Split.TeleopKeyHolderLocal\">TeleopKeyHolderLocal</a></td><td>key holder at the local site: sends Enc(xm), Enc(vm), Enc(am), Enc(sign vm) and the local gains, decrypts tau_m</td></tr>
<tr><td><a href=\"modelica://EncDyn.Split.TeleopKeyHolderRemote\">TeleopKeyHolderRemote</a></td><td>key holder at the remote site: the same for xs, vs, as, decrypts tau_s</td></tr>
<tr><td><a href=\"modelica://EncDyn.Split.TeleopControllerCloud\">TeleopControllerCloud</a></td><td>evaluator: eqs. (8)-(9) on ciphertexts</td></tr>
<tr><td><a href=\"modelica://EncDyn.Split.DuffingSensor\">DuffingSensor</a></td><td>key holder of the Duffing system: holds the state, sends its encodings, decrypts the next state</td></tr>
<tr><td><a href=\"modelica://EncDyn.Split.DuffingCloudUpdate\">DuffingCloudUpdate</a></td><td>evaluator: eqs. (3)-(5) on ciphertexts</td></tr>
</table>
<p><b>Ciphertext variables.</b> A ciphertext crosses a model boundary as <code>Integer c[n]</code>, exported as
the FMU variables <code>c[1]..c[n]</code>: the wire form of <code>cipher.h</code> (header, the used value
limbs of c mod N, with <code>diagnose = true</code> the shadow plaintext, then zeros). n is fixed per system
(<code>wireLimbs</code> of <a href=\"modelica://EncDyn.Split.PartialTeleopWire\">PartialTeleopWire</a> and <a href=\"modelica://EncDyn.Split.PartialDuffingWire\">PartialDuffingWire</a>, as in the native FMUs); a key whose ciphertexts
do not fit stops the simulation at the first <a href=\"modelica://EncDyn.Cipher.pack\">pack</a>, and a
diagnostic shadow that does not fit is dropped (that decryption is then unclassified).</p>
<p><b>FMI 3.0 Binary wires are native-only.</b> The native FMUs also build as FMI 3.0 twins
(<code>&lt;Model&gt;_fmi3.fmu</code>), in which each ciphertext is one <code>Binary</code> variable instead of
<code>c[1]..c[n]</code>. This library stays at FMI 2.0 Integer arrays: OpenModelica's User's Guide states FMI
export for Model Exchange 1.0/2.0 and Co-Simulation 2.0 only, and FMI 3.0 export (with an
<code>ExternalObject</code> as a Binary variable among its items) is an open, unmerged pull request of
OpenModelica (OpenModelica/OpenModelica#15692) at the time of writing. So a graph that wires Binary
ciphertexts uses the native FMUs; the lattice schemes, whose ciphertexts are 65-400 KB, are native-only for
the same reason (docs/modelica.md).</p>
<p><b>Keys.</b> Give the key holders the secret key file of <code>encdyn cipher keygen</code> as
<code>keyFile</code> and the evaluator its public file as <code>publicFile</code>, or leave
<code>keyFile</code> empty and give the key holders one <code>seed</code> (the key is then derived as in the
monolithic models, which makes the split and monolithic runs comparable). Every model outputs
<code>keyId</code>; they must all be equal.</p>
<p><b>Timing</b> (as the native FMUs): the teleoperation models evaluate at initialization and at every
<code>sample(Ts/2, Ts)</code> event from the inputs held since the communication point before it. The
DuffingSensor decrypts the next state and sends the new encodings at each sample, one update per sample,
so it must run with a communication step h = Ts and before DuffingCloudUpdate (Gauss-Seidel), which computes
its outputs from its inputs whenever they change. An evaluator keeps its outputs at 0 while none of its
inputs holds a ciphertext yet.</p>
</html>"));
end Split;
