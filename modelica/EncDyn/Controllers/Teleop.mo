within EncDyn.Controllers;
block Teleop "Teleoperation controller, eqs. (8)-(9), in floating point"
  extends PartialTeleop;
equation
  when {initial(), trigger} then
    tau_m = (mm - mms)*am + kp*(xs - xm) + kd*(vs - vm) + cf*mu_m*sign(vm);
    tau_s = (ms - mms)*as + kp*(xm - xs) + kd*(vm - vs) + cf*mu_s*sign(if seedSignDefect then vm else vs);
  end when;
  annotation (Documentation(info="<html>
<p>Eqs. (8)-(9) in floating point: the plaintext reference of
<a href=\"modelica://EncDyn.Controllers.TeleopEncrypted\">TeleopEncrypted</a>.</p>
</html>"));
end Teleop;
