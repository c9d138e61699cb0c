within EncDyn.Plants;
block Duffing "Duffing oscillator, eqs. (3)-(5) stepped at Ts in floating point"
  extends PartialDuffing;
  parameter Boolean seedProfile = false
    "true: the seed authors' choices (forcing gamma sin(omega t + omega pi/2); encrypted: Ts at scale 2, v at scale 4, x at scale 3, nu and lambda >= 31); false: eqs. (2)-(5)";
equation
  when sample(0.5*Ts, Ts) then
    k = pre(k) + 1;
    x = pre(x) + Ts*pre(v);
    v = pre(v) + Ts*((if seedProfile then gamma*sin(omega*(t0 + pre(k)*Ts) + omega*pi/2)
                      else gamma*cos(omega*(t0 + pre(k)*Ts))) - delta*pre(v) - alpha*pre(x) - beta*pre(x)^3);
  end when;
  annotation (Documentation(info="<html>
<p>The explicit update of eqs. (3)-(5) without encryption:</p>
<pre>a_k     = F(t_k) - delta v_k - alpha x_k - beta x_k^3
v_(k+1) = v_k + Ts a_k
x_(k+1) = x_k + Ts v_k</pre>
<p>It is the plaintext reference of <a href=\"modelica://EncDyn.Plants.DuffingEncrypted\">DuffingEncrypted</a>.</p>
</html>"));
end Duffing;
