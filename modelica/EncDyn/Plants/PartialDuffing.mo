within EncDyn.Plants;
partial block PartialDuffing "Parameters, outputs and sample counter shared by the Duffing models"
  parameter Real alpha = 1 "Linear stiffness alpha";
  parameter Real beta = 0.04 "Cubic stiffness beta";
  parameter Real delta = 1 "Damping delta";
  parameter Real gamma = 0.1 "Forcing amplitude gamma";
  parameter Real omega(unit="rad/s") = 1.2 "Forcing angular frequency omega";
  parameter Real x0 = 1 "Initial position x_0";
  parameter Real v0 = 0 "Initial velocity v_0";
  parameter Real Ts(unit="s", min=0) = 0.01 "Sample time T_s";
  output Real x(start=x0, fixed=true) "Position x_k, held between samples";
  output Real v(start=v0, fixed=true) "Velocity v_k, held between samples";
protected
  constant Real pi = 3.14159265358979323846;
  Integer k(start=0, fixed=true) "Updates done: x, v are x_k, v_k";
  parameter Real t0(fixed=false) "Start time";
initial equation
  t0 = time;
  annotation (Documentation(info="<html>
<p>Update k happens at the event <code>sample(Ts/2, Ts)</code> number k, that is at t = (k - 1/2) Ts, and
computes x_k, v_k from x_(k-1), v_(k-1) with the forcing cos(omega t_(k-1)), t_(k-1) = t_0 + (k-1) Ts counted from the start time t_0,
not read from the clock. Between events the outputs are held, so at every communication point t = j Ts the
outputs are x_j, v_j: exactly j updates have happened, as the FMU contract requires, whether the tool
handles an event at the end of one step or at the start of the next (there is none at a communication
point). See <a href=\"modelica://EncDyn.UsersGuide.Timing\">UsersGuide.Timing</a>.</p>
<p>The forcing of eq. (2) is gamma cos(omega t); Duffing and DuffingEncrypted have a <code>seedProfile</code> whose
forcing is gamma sin(omega t + omega pi/2), the Simulink sine block of the seed authors' model.</p>
</html>"));
end PartialDuffing;
