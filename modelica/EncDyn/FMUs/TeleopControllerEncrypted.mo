within EncDyn.FMUs;
block TeleopControllerEncrypted "FMU TeleopControllerEncrypted: Teleoperation controller, eqs. (8)-(9), in ciphertext"
  extends EncDyn.Controllers.TeleopEncrypted;
  annotation (
    experiment(StartTime=0, StopTime=4, Interval=0.004),
    Documentation(info="<html>
<p>The contract model <code>TeleopControllerEncrypted</code>: <a href=\"modelica://EncDyn.Controllers.TeleopEncrypted\">EncDyn.Controllers.TeleopEncrypted</a> unchanged, exported as
<code>TeleopControllerEncrypted.fmu</code>.</p>
</html>"));
end TeleopControllerEncrypted;
