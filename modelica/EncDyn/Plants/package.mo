within EncDyn;
package Plants "Duffing oscillator (plain and encrypted) and the two teleoperation plants"
  annotation (Documentation(info="<html>
<p>The dynamic systems of the two case studies of the seed paper:</p>
<ul>
<li><a href=\"modelica://EncDyn.Plants.Duffing\">Duffing</a> and
<a href=\"modelica://EncDyn.Plants.DuffingEncrypted\">DuffingEncrypted</a>: eq. (2) discretised with step Ts as
in eqs. (3)-(5), in floating point and in ciphertext.</li>
<li><a href=\"modelica://EncDyn.Plants.TeleopLocal\">TeleopLocal</a> (eq. 6, operator force profile) and
<a href=\"modelica://EncDyn.Plants.TeleopRemote\">TeleopRemote</a> (eq. 7, wall contact): continuous
mass-damper-friction plants driven by an actuator force input.</li>
</ul>
<p>Sampling of the Duffing models: see <a href=\"modelica://EncDyn.UsersGuide.Timing\">UsersGuide.Timing</a>.</p>
</html>"));
end Plants;
