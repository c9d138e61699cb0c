within EncDyn.Plants;
block TeleopRemote "Remote plant, eq. (7), in contact with a spring-damper wall at x_wall"
  extends PartialTeleopPlant(m=3, b=4, mu=0.5);
  parameter Real x_wall(unit="m") = 0.2 "Wall position";
  parameter Real k_wall(unit="N/m") = 2000 "Wall stiffness";
  parameter Real b_wall(unit="N.s/m") = 20 "Wall damping";
  output Real f_s(unit="N") "Wall force on the arm, pushing back";
equation
  f_s = if x > x_wall then max(0, k_wall*(x - x_wall) + b_wall*v) else 0;
  fEnv = -f_s;
  annotation (Documentation(info="<html>
<p>m_s a_s + b_s v_s + mu_s sign(v_s) = tau_s - f_s, with the wall force
f_s = max(0, k_wall (x - x_wall) + b_wall v) while x &gt; x_wall and 0 otherwise: it pushes the arm back
and never pulls it into the wall (a state event at contact).</p>
</html>"));
end TeleopRemote;
