within EncDyn.Plants;
block TeleopRemote "Remote plant, eq. (7), in contact with a spring-damper wall at x_wall"
  extends PartialTeleopPlant;
  parameter Real x_wall = 0.1 "Wall position (m)";
  parameter Real k_wall = 1000 "Wall stiffness (N/m)";
  parameter Real b_wall = 10 "Wall damping (N s/m)";
  output Real f_s "Wall force on the plant, pushing back (N)";
equation
  f_s = if x > x_wall then k_wall*(x - x_wall) + b_wall*v else 0;
  fEnv = -f_s;
  annotation (Documentation(info="<html>
<p>m_s a_s + b_s v_s + mu_s sign(v_s) = tau_s - f_s, with the wall force
f_s = k_wall (x - x_wall) + b_wall v while x &gt; x_wall and 0 otherwise (a state event at contact).</p>
</html>"));
end TeleopRemote;
