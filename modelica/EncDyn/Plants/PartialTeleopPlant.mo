within EncDyn.Plants;
partial block PartialTeleopPlant "Mass with viscous damping and Coulomb friction driven by an actuator force"
  parameter Real m(min=0) = 0.5 "Mass (kg)";
  parameter Real b = 2 "Viscous damping (N s/m)";
  parameter Real mu = 0.1 "Coulomb friction (N)";
  parameter Real x0 = 0 "Initial position (m)";
  parameter Real v0 = 0 "Initial velocity (m/s)";
  parameter Real hInt(min=0) = 1e-4
    "Fixed internal step of the native FMU (s); the OpenModelica FMU integrates with CVODE instead";
  input Real tau(start=0) "Actuator force (N), held over a communication step";
  output Real x(start=x0, fixed=true) "Position (m)";
  output Real v(start=v0, fixed=true) "Velocity (m/s)";
  output Real a "Acceleration (m/s2) of the ODE with the held input";
protected
  Real fEnv "Environment force along +x (N)";
equation
  der(x) = v;
  der(v) = a;
  m*a = tau + fEnv - b*v - mu*noEvent(sign(v));
  annotation (Documentation(info="<html>
<p>m a + b v + mu sign(v) = tau + f, with f the environment force of the concrete plant. sign(v) is
evaluated without event generation (<code>noEvent</code>), like the native FMU's fixed-step integrator:
Coulomb friction around v = 0 would otherwise produce an event at every zero crossing of the velocity.</p>
<p>Exported with <code>--fmiFlags=s:cvode</code> (see <a href=\"modelica://EncDyn.UsersGuide.Export\">UsersGuide.Export</a>);
OpenModelica's default co-simulation solver would take a single forward Euler step per communication step.
<code>hInt</code> is part of the FMU contract and sets the native FMU's sub-steps; CVODE chooses its own.</p>
</html>"));
end PartialTeleopPlant;
