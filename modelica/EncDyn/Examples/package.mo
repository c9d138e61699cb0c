within EncDyn;
package Examples "Closed-loop case studies to simulate in OMEdit"
  annotation (Documentation(info="<html>
<p>Single Modelica models of the two case studies of the seed paper, with <code>experiment</code>
annotations, for simulating inside OMEdit (the FMU co-simulation of the same systems runs from the
<code>encdyn</code> command line):</p>
<ul>
<li><a href=\"modelica://EncDyn.Examples.DuffingComparison\">DuffingComparison</a>: plaintext and encrypted
Duffing oscillator side by side, with their difference.</li>
<li><a href=\"modelica://EncDyn.Examples.TeleoperationPlain\">TeleoperationPlain</a> and
<a href=\"modelica://EncDyn.Examples.TeleoperationEncrypted\">TeleoperationEncrypted</a>: local plant,
controller and remote plant in one closed loop.</li>
</ul>
<p>In one Modelica model the controller samples the plant states directly; in the FMU co-simulation each
connection adds the one-step delay of the master (Jacobi), so the two agree only up to that delay.</p>
</html>"));
end Examples;
