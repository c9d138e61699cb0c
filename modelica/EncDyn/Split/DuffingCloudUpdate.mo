within EncDyn.Split;
block DuffingCloudUpdate "Keyless evaluator of the split Duffing system: eqs. (3)-(5) on ciphertexts"
  extends EncDyn.Cipher.Evaluator.PartialEvaluator;
  extends PartialDuffingWire;
  input Integer cx[wireLimbs](each start=0) "Enc_1(x), from DuffingSensor";
  input Integer cv[wireLimbs](each start=0) "Enc_1(v), from DuffingSensor";
  input Integer cx3[wireLimbs](each start=0) "Enc_1(x^3), from DuffingSensor";
  input Integer ccos[wireLimbs](each start=0) "Enc_1(cos(omega t)), from DuffingSensor";
  input Integer cv3[wireLimbs](each start=0) "Enc_3(v): v at scale 3, the term v_next adds, from DuffingSensor";
  input Integer cx2[wireLimbs](each start=0) "Enc_2(x): x at scale 2, the term x_next adds, from DuffingSensor";
  input Integer cTs[wireLimbs](each start=0) "Enc_1(Ts), from DuffingSensor";
  input Integer cGamma[wireLimbs](each start=0) "Enc_1(gamma), from DuffingSensor";
  input Integer cNegDelta[wireLimbs](each start=0) "Enc_1(-delta), from DuffingSensor";
  input Integer cNegAlpha[wireLimbs](each start=0) "Enc_1(-alpha), from DuffingSensor";
  input Integer cNegBeta[wireLimbs](each start=0) "Enc_1(-beta), from DuffingSensor";
  output Integer cvNext[wireLimbs](each start=0, each fixed=true) "v_next = Ts a + v, scale 3";
  output Integer cxNext[wireLimbs](each start=0, each fixed=true) "x_next = Ts v + x, scale 2";
algorithm
  // No sample time of its own: the outputs follow the inputs, evaluated whenever they change (at the
  // communication points, where the sensor's new ciphertexts arrive).
  if EncDyn.Cipher.received(cat(1, cx, cv, cx3, ccos, cv3, cx2, cTs, cGamma, cNegDelta, cNegAlpha, cNegBeta)) then
    (cvNext, cxNext) := duffingUpdateCloud(pub, cx, cv, cx3, ccos, cv3, cx2, cTs, cGamma, cNegDelta, cNegAlpha,
      cNegBeta, wireLimbs);
  end if;
  refusedCalls := EncDyn.Cipher.Evaluator.refusedCalls(pub);
  annotation (Documentation(info="<html>
<p>Computes <a href=\"modelica://EncDyn.Split.duffingUpdateCloud\">duffingUpdateCloud</a> from the ciphertexts
<a href=\"modelica://EncDyn.Split.DuffingSensor\">DuffingSensor</a> sends; its outputs stay 0 while nothing has
arrived. Like the native FMU it has no sample time: its outputs are a function of its inputs (pure
operations on the public context, no randomness), evaluated where the inputs change, so after a
<code>doStep</code> they are the update of the ciphertexts set before it. Its only key material is
<code>publicFile</code> (<a href=\"modelica://EncDyn.Cipher.Evaluator.PartialEvaluator\">PartialEvaluator</a>).</p>
</html>"));
end DuffingCloudUpdate;
