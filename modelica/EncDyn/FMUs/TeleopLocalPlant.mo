within EncDyn.FMUs;
block TeleopLocalPlant "FMU TeleopLocalPlant: Local teleoperation plant, eq. (6)"
  extends EncDyn.Plants.TeleopLocal;
  annotation (
    experiment(StartTime=0, StopTime=4, Interval=0.004),
    Documentation(info="<html>
<p>The contract model <code>TeleopLocalPlant</code>: <a href=\"modelica://EncDyn.Plants.TeleopLocal\">EncDyn.Plants.TeleopLocal</a> unchanged, exported as
<code>TeleopLocalPlant.fmu</code>.</p>
</html>"));
end TeleopLocalPlant;
