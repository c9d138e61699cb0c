within EncDyn.Plants;
block TeleopLocal "Local (operator) plant, eq. (6), with the operator force profile f_m"
  extends PartialTeleopPlant;
  parameter Real f_amp(unit="N") = 2 "Operator force amplitude";
  parameter Real f_start(unit="s") = 0.5 "Time the operator starts pushing";
  parameter Real f_stop(unit="s") = 2.5 "Time the operator lets go";
  output Real f_m(unit="N") "Operator force";
equation
  f_m = if time >= f_start and time < f_stop then f_amp else 0;
  fEnv = f_m;
  annotation (Documentation(info="<html>
<p>m_m a_m + b_m v_m + mu_m sign(v_m) = tau_m + f_m, with f_m = f_amp for f_start &lt;= t &lt; f_stop
and 0 otherwise (time events at f_start and f_stop).</p>
</html>"));
end TeleopLocal;
