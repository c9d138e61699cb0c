within EncDyn.Plants;
partial block PartialTeleopPlant "Mass with viscous damping and Coulomb stick-slip friction driven by an actuator force"
  parameter Real m(unit="kg", min=0) = 0.8 "Mass";
  parameter Real b(unit="N.s/m") = 1 "Viscous damping";
  parameter Real mu(unit="N") = 0.1 "Coulomb friction";
  parameter Real x0(unit="m") = 0 "Initial position";
  parameter Real v0(unit="m/s") = 0 "Initial velocity";
  parameter Real hInt(unit="s", min=0) = 0.001
    "Internal RK4 step of the native FMU; the OpenModelica FMU integrates with CVODE instead";
  input Real tau(unit="N", start=0) "Actuator force, held over a communication step";
  output Real x(unit="m", start=x0, fixed=true) "Position";
  output Real v(unit="m/s", start=v0, fixed=true) "Velocity";
  output Real a(unit="m/s2") "Acceleration of the ODE with the held input";
protected
  Real fEnv(unit="N") "Environment force along +x";
  Real fApplied(unit="N") = tau + fEnv "Force on the mass apart from damping and friction";
  Integer dir "Friction direction: sign of v while slipping, 0 while stuck";
initial equation
  dir = if v0 > 0 then 1 elseif v0 < 0 then -1 elseif abs(fApplied) > mu then (if fApplied > 0 then 1 else -1) else 0;
equation
  der(x) = v;
  der(v) = a;
  a = if mu > 0 and dir == 0 then 0 else (fApplied - b*v - mu*dir)/m;
  when mu > 0 and (pre(dir) > 0 and v < 0 or pre(dir) < 0 and v > 0) then
    dir = 0;
    reinit(v, 0);
  elsewhen mu > 0 and pre(dir) == 0 and abs(fApplied) > mu then
    dir = if fApplied > 0 then 1 else -1;
  end when;
  annotation (Documentation(info="<html>
<p>m a + b v + mu sign(v) = tau + f, with f the environment force of the concrete plant, and the friction
rule of the native FMUs: while the mass moves the friction opposes its velocity; when friction reverses the
velocity the mass stops (v = 0); at rest it sticks (v = 0, a = 0) as long as |tau + f| &lt;= mu and
otherwise starts moving in the direction of tau + f. With mu = 0 there is no friction and no event.</p>
<p>The stops and starts are events (the velocity reversal a state event, the start a change of the applied
force), so no tool chatters around v = 0.</p>
<p>Exported with <code>--fmiFlags=s:cvode</code> (see <a href=\"modelica://EncDyn.UsersGuide.Export\">UsersGuide.Export</a>);
OpenModelica's default co-simulation solver would take one forward Euler step per communication step.
<code>hInt</code> is part of the FMU contract and sets the native FMU's RK4 sub-steps; CVODE chooses its own.</p>
</html>"));
end PartialTeleopPlant;
