within EncDyn.FMUs;
block DuffingEncrypted "FMU DuffingEncrypted: Duffing oscillator, eqs. (3)-(5) in ciphertext"
  extends EncDyn.Plants.DuffingEncrypted;
  annotation (
    experiment(StartTime=0, StopTime=20, Interval=0.01),
    Documentation(info="<html>
<p>The contract model <code>DuffingEncrypted</code>: <a href=\"modelica://EncDyn.Plants.DuffingEncrypted\">EncDyn.Plants.DuffingEncrypted</a> unchanged, exported as
<code>DuffingEncrypted.fmu</code>.</p>
</html>"));
end DuffingEncrypted;
