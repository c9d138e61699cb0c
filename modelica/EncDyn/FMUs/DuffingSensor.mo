within EncDyn.FMUs;
block DuffingSensor "FMU DuffingSensor: Key holder of the split Duffing system"
  extends EncDyn.Split.DuffingSensor;
  annotation (
    experiment(StartTime=0, StopTime=20, Interval=0.01),
    Documentation(info="<html>
<p>The contract model <code>DuffingSensor</code>: <a href=\"modelica://EncDyn.Split.DuffingSensor\">EncDyn.Split.DuffingSensor</a> unchanged, exported as
<code>DuffingSensor.fmu</code>.</p>
</html>"));
end DuffingSensor;
