within EncDyn.Controllers;
partial block PartialTeleop "Parameters, inputs and outputs of the teleoperation controller"
  parameter Real mm(unit="kg") = 0.8 "Local (master) mass m_m";
  parameter Real ms(unit="kg") = 3 "Remote (slave) mass m_s";
  parameter Real mms(unit="kg") = 0.5 "Apparent mass m_ms both arms are given";
  parameter Real mu_m(unit="N") = 0.1 "Local friction mu_m";
  parameter Real mu_s(unit="N") = 0.5 "Remote friction mu_s";
  parameter Real kp(unit="N/m") = 300 "Position coupling gain k_p";
  parameter Real kd(unit="N.s/m") = 12 "Velocity coupling gain k_d";
  parameter Real cf = 0.9 "Friction compensation factor";
  parameter Real Ts(unit="s", min=0) = 0.004 "Sample time T_s";
  parameter Boolean seedSignDefect = false
    "true: tau_s compensates friction with sign(vm), as the paper's seed code does (kept to measure that defect); false: sign(vs), eq. (9)";
  input Real xm(unit="m", start=0) "Local position";
  input Real vm(unit="m/s", start=0) "Local velocity";
  input Real am(unit="m/s2", start=0) "Local acceleration";
  input Real xs(unit="m", start=0) "Remote position";
  input Real vs(unit="m/s", start=0) "Remote velocity";
  input Real as(unit="m/s2", start=0) "Remote acceleration";
  output Real tau_m(unit="N", start=0, fixed=true) "Local actuator force, eq. (8), held between samples";
  output Real tau_s(unit="N", start=0, fixed=true) "Remote actuator force, eq. (9), held between samples";
protected
  Boolean trigger = sample(0.5*Ts, Ts) "Samples at t = (k + 1/2) Ts";
  annotation (Documentation(info="<html>
<p>The controller evaluates at initialization (from the inputs set then, so its initial outputs follow
from the plants' initial outputs) and at every <code>sample(Ts/2, Ts)</code> event. In a co-simulation the
inputs are held over a communication step, so an evaluation at t = (k + 1/2) Ts uses the values set at the
communication point k Ts and its result is visible at (k + 1) Ts: inputs sampled at the start of a doStep,
outputs shown from its end on, as the FMU contract requires. With a doStep h = n Ts the controller evaluates
n times on the same held inputs, which gives the same outputs as once (the controller has no state).</p>
</html>"));
end PartialTeleop;
