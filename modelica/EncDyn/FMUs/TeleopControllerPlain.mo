within EncDyn.FMUs;
block TeleopControllerPlain "FMU TeleopControllerPlain: Teleoperation controller, eqs. (8)-(9), in floating point"
  extends EncDyn.Controllers.Teleop;
  annotation (
    experiment(StartTime=0, StopTime=4, Interval=0.004),
    Documentation(info="<html>
<p>The contract model <code>TeleopControllerPlain</code>: <a href=\"modelica://EncDyn.Controllers.Teleop\">EncDyn.Controllers.Teleop</a> unchanged, exported as
<code>TeleopControllerPlain.fmu</code>.</p>
</html>"));
end TeleopControllerPlain;
