within EncDyn;
package Controllers "Bilateral teleoperation controller of eqs. (8)-(9), plain and encrypted"
  annotation (Documentation(info="<html>
<p>The symmetric PD controller with inertial and friction compensation of the seed paper, sampled at Ts:</p>
<pre>tau_m = (mm - mms) am + kp (xs - xm) + kd (vs - vm) + cf mu_m sign(vm)
tau_s = (ms - mms) as + kp (xm - xs) + kd (vm - vs) + cf mu_s sign(vs)</pre>
<ul>
<li><a href=\"modelica://EncDyn.Controllers.Teleop\">Teleop</a>: in floating point.</li>
<li><a href=\"modelica://EncDyn.Controllers.TeleopEncrypted\">TeleopEncrypted</a>: gains and signals in
ciphertext, torques decrypted.</li>
</ul>
<p>Sampling: see <a href=\"modelica://EncDyn.UsersGuide.Timing\">UsersGuide.Timing</a>.</p>
</html>"));
end Controllers;
