within EncDyn.FMUs;
block TeleopKeyHolderLocal "FMU TeleopKeyHolderLocal: Key holder at the local site of the split teleoperation"
  extends EncDyn.Split.TeleopKeyHolderLocal;
  annotation (
    experiment(StartTime=0, StopTime=4, Interval=0.004),
    Documentation(info="<html>
<p>The contract model <code>TeleopKeyHolderLocal</code>: <a href=\"modelica://EncDyn.Split.TeleopKeyHolderLocal\">EncDyn.Split.TeleopKeyHolderLocal</a> unchanged, exported as
<code>TeleopKeyHolderLocal.fmu</code>.</p>
</html>"));
end TeleopKeyHolderLocal;
