within EncDyn.Split;
pure function duffingUpdateCloud "One update of eqs. (3)-(5) on the sensor's ciphertexts, with the public context only"
  import EncDyn.Cipher.nLimbs;
  import EncDyn.Cipher.Evaluator.{PublicContext, unpack, pack, add, mul};
  input PublicContext pub;
  input Integer cx[:] "Enc_1(x_k)";
  input Integer cv[:] "Enc_1(v_k)";
  input Integer cx3[:] "Enc_1(x_k^3)";
  input Integer ccos[:] "Enc_1(cos(omega t_k))";
  input Integer cv3[:] "Enc_3(v_k)";
  input Integer cx2[:] "Enc_2(x_k)";
  input Integer cTs[:] "Enc_1(Ts)";
  input Integer cGamma[:] "Enc_1(gamma)";
  input Integer cNegDelta[:] "Enc_1(-delta)";
  input Integer cNegAlpha[:] "Enc_1(-alpha)";
  input Integer cNegBeta[:] "Enc_1(-beta)";
  input Integer wireLimbs "Length of the wire arrays";
  output Integer cvNext[wireLimbs] "Enc_3(v_(k+1)), eq. (4)";
  output Integer cxNext[wireLimbs] "Enc_2(x_(k+1)), eq. (5)";
protected
  Integer x[nLimbs] = unpack(pub, cx);
  Integer v[nLimbs] = unpack(pub, cv);
  Integer ts[nLimbs] = unpack(pub, cTs);
  Integer a[nLimbs] "Enc(a_k), scale 2, eq. (3)";
algorithm
  a := add(pub, add(pub, add(pub, mul(pub, unpack(pub, cGamma), unpack(pub, ccos)), mul(pub, unpack(pub, cNegDelta), v)),
                mul(pub, unpack(pub, cNegAlpha), x)),
           mul(pub, unpack(pub, cNegBeta), unpack(pub, cx3)));
  cvNext := pack(pub, add(pub, mul(pub, ts, a), unpack(pub, cv3)), wireLimbs);
  cxNext := pack(pub, add(pub, mul(pub, ts, v), unpack(pub, cx2)), wireLimbs);
  annotation (Documentation(info="<html>
<p>The update of <a href=\"modelica://EncDyn.Plants.duffingUpdateEncrypted\">duffingUpdateEncrypted</a> on
what <a href=\"modelica://EncDyn.Split.DuffingSensor\">DuffingSensor</a> sends, in the order of the native
DuffingCloudUpdate:</p>
<pre>Enc(a_k)     = Enc(gamma) Enc(cos) + Enc(-delta) Enc(v_k) + Enc(-alpha) Enc(x_k) + Enc(-beta) Enc(x_k^3)  (scale 2)
Enc(v_(k+1)) = Enc(Ts) Enc(a_k) + Enc_3(v_k)                                                         (scale 3)
Enc(x_(k+1)) = Enc(Ts) Enc(v_k) + Enc_2(x_k)                                                         (scale 2)</pre>
<p>Pure: see <a href=\"modelica://EncDyn.Cipher.Evaluator\">EncDyn.Cipher.Evaluator</a>.</p>
</html>"));
end duffingUpdateCloud;
