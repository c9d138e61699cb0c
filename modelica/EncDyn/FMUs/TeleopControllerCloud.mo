within EncDyn.FMUs;
block TeleopControllerCloud "FMU TeleopControllerCloud: Keyless evaluator of the split teleoperation, eqs. (8)-(9) on ciphertexts"
  extends EncDyn.Split.TeleopControllerCloud;
  annotation (
    experiment(StartTime=0, StopTime=4, Interval=0.004),
    Documentation(info="<html>
<p>The contract model <code>TeleopControllerCloud</code>: <a href=\"modelica://EncDyn.Split.TeleopControllerCloud\">EncDyn.Split.TeleopControllerCloud</a> unchanged, exported as
<code>TeleopControllerCloud.fmu</code>.</p>
</html>"));
end TeleopControllerCloud;
