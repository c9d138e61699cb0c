within EncDyn.FMUs;
block DuffingCloudUpdate "FMU DuffingCloudUpdate: Keyless evaluator of the split Duffing system, eqs. (3)-(5) on ciphertexts"
  extends EncDyn.Split.DuffingCloudUpdate;
  annotation (
    experiment(StartTime=0, StopTime=20, Interval=0.01),
    Documentation(info="<html>
<p>The contract model <code>DuffingCloudUpdate</code>: <a href=\"modelica://EncDyn.Split.DuffingCloudUpdate\">EncDyn.Split.DuffingCloudUpdate</a> unchanged, exported as
<code>DuffingCloudUpdate.fmu</code>.</p>
</html>"));
end DuffingCloudUpdate;
