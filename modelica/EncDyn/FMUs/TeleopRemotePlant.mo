within EncDyn.FMUs;
block TeleopRemotePlant "FMU TeleopRemotePlant: Remote teleoperation plant, eq. (7)"
  extends EncDyn.Plants.TeleopRemote;
  annotation (
    experiment(StartTime=0, StopTime=4, Interval=0.004),
    Documentation(info="<html>
<p>The contract model <code>TeleopRemotePlant</code>: <a href=\"modelica://EncDyn.Plants.TeleopRemote\">EncDyn.Plants.TeleopRemote</a> unchanged, exported as
<code>TeleopRemotePlant.fmu</code>.</p>
</html>"));
end TeleopRemotePlant;
