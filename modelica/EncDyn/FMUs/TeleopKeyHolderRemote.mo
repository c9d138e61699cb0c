within EncDyn.FMUs;
block TeleopKeyHolderRemote "FMU TeleopKeyHolderRemote: Key holder at the remote site of the split teleoperation"
  extends EncDyn.Split.TeleopKeyHolderRemote;
  annotation (
    experiment(StartTime=0, StopTime=4, Interval=0.004),
    Documentation(info="<html>
<p>The contract model <code>TeleopKeyHolderRemote</code>: <a href=\"modelica://EncDyn.Split.TeleopKeyHolderRemote\">EncDyn.Split.TeleopKeyHolderRemote</a> unchanged, exported as
<code>TeleopKeyHolderRemote.fmu</code>.</p>
</html>"));
end TeleopKeyHolderRemote;
