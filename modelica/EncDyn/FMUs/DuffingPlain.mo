within EncDyn.FMUs;
block DuffingPlain "FMU DuffingPlain: Duffing oscillator, eqs. (3)-(5) in floating point"
  extends EncDyn.Plants.Duffing;
  annotation (
    experiment(StartTime=0, StopTime=20, Interval=0.01),
    Documentation(info="<html>
<p>The contract model <code>DuffingPlain</code>: <a href=\"modelica://EncDyn.Plants.Duffing\">EncDyn.Plants.Duffing</a> unchanged, exported as
<code>DuffingPlain.fmu</code>.</p>
</html>"));
end DuffingPlain;
