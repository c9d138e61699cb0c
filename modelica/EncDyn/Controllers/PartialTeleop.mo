within EncDyn.Controllers;
partial block PartialTeleop "Parameters, inputs and outputs of the teleoperation controller"
  parameter Real mm = 0.5 "Local plant mass m_m (kg)";
  parameter Real ms = 0.5 "Remote plant mass m_s (kg)";
  parameter Real mms = 0.4 "Compensated mass m_ms (kg)";
  parameter Real mu_m = 0.1 "Local Coulomb friction mu_m (N)";
  parameter Real mu_s = 0.1 "Remote Coulomb friction mu_s (N)";
  parameter Real kp = 100 "Position gain k_p (N/m)";
  parameter Real kd = 10 "Velocity gain k_d (N s/m)";
  parameter Real cf = 0.9 "Friction compensation factor";
  parameter Real Ts(min=0) = 0.004 "Sample time T_s (s)";
  input Real xm(start=0) "Local position (m)";
  input Real vm(start=0) "Local velocity (m/s)";
  input Real am(start=0) "Local acceleration (m/s2)";
  input Real xs(start=0) "Remote position (m)";
  input Real vs(start=0) "Remote velocity (m/s)";
  input Real as(start=0) "Remote acceleration (m/s2)";
  output Real tau_m(start=0, fixed=true) "Local actuator force (N), held between samples";
  output Real tau_s(start=0, fixed=true) "Remote actuator force (N), held between samples";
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
