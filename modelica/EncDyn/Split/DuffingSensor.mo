within EncDyn.Split;
block DuffingSensor "Key holder of the split Duffing system: holds the state, sends its encodings, decrypts the next state"
  extends EncDyn.Plants.PartialDuffing;
  extends PartialDuffingWire;
  extends EncDyn.Cipher.PartialKeyHolder(lambda=256, rhoPrime=36);
  input Integer cxNext[wireLimbs](each start=0) "x_next = Ts v + x, scale 2, from DuffingCloudUpdate";
  input Integer cvNext[wireLimbs](each start=0) "v_next = Ts a + v, scale 3, from DuffingCloudUpdate";
  output Integer cx[wireLimbs](each start=0, each fixed=true) "Enc_1(x)";
  output Integer cv[wireLimbs](each start=0, each fixed=true) "Enc_1(v)";
  output Integer cx3[wireLimbs](each start=0, each fixed=true) "Enc_1(x^3)";
  output Integer ccos[wireLimbs](each start=0, each fixed=true) "Enc_1(cos(omega t))";
  output Integer cv3[wireLimbs](each start=0, each fixed=true) "Enc_3(v): v at scale 3, the term v_next adds";
  output Integer cx2[wireLimbs](each start=0, each fixed=true) "Enc_2(x): x at scale 2, the term x_next adds";
  output Integer cTs[wireLimbs](each start=0, each fixed=true) "Enc_1(Ts)";
  output Integer cGamma[wireLimbs](each start=0, each fixed=true) "Enc_1(gamma)";
  output Integer cNegDelta[wireLimbs](each start=0, each fixed=true) "Enc_1(-delta)";
  output Integer cNegAlpha[wireLimbs](each start=0, each fixed=true) "Enc_1(-alpha)";
  output Integer cNegBeta[wireLimbs](each start=0, each fixed=true) "Enc_1(-beta)";
algorithm
  when {initial(), sample(0.5*Ts, Ts)} then
    if not initial() then
      // the evaluator's update of what was sent at the last sample, v first as DuffingEncrypted
      v := EncDyn.Cipher.decryptFromWire(ctx, cvNext);
      x := EncDyn.Cipher.decryptFromWire(ctx, cxNext);
      k := k + 1;
    end if;
    cx := EncDyn.Cipher.encryptToWire(ctx, x, 1, wireLimbs);
    cv := EncDyn.Cipher.encryptToWire(ctx, v, 1, wireLimbs);
    cx3 := EncDyn.Cipher.encryptToWire(ctx, x*x*x, 1, wireLimbs);
    ccos := EncDyn.Cipher.encryptToWire(ctx, cos(omega*(t0 + k*Ts)), 1, wireLimbs);
    cv3 := EncDyn.Cipher.encryptToWire(ctx, v, 3, wireLimbs);
    cx2 := EncDyn.Cipher.encryptToWire(ctx, x, 2, wireLimbs);
    cTs := EncDyn.Cipher.encryptToWire(ctx, Ts, 1, wireLimbs);
    cGamma := EncDyn.Cipher.encryptToWire(ctx, gamma, 1, wireLimbs);
    cNegDelta := EncDyn.Cipher.encryptToWire(ctx, -delta, 1, wireLimbs);
    cNegAlpha := EncDyn.Cipher.encryptToWire(ctx, -alpha, 1, wireLimbs);
    cNegBeta := EncDyn.Cipher.encryptToWire(ctx, -beta, 1, wireLimbs);
    (overflowPlaintext, overflowNoise, overflowEvents, maxPlaintextBits, maxNoiseBits,
      unclassifiedDecryptions) :=
      EncDyn.Cipher.diagnostics(ctx);
  end when;
  annotation (Documentation(info="<html>
<p>The state x, v starts at x0, v0. At initialization and at every sample it sends, each freshly encrypted,
Enc_1(x), Enc_1(v), Enc_1(x^3), Enc_1(cos(omega t_k)), Enc_3(v), Enc_2(x) and the parameters Enc_1(Ts),
Enc_1(gamma), Enc_1(-delta), Enc_1(-alpha), Enc_1(-beta): the encodings of
<a href=\"modelica://EncDyn.Plants.DuffingEncrypted\">DuffingEncrypted</a>, with x^3 computed as x x x as the
native FMUs do. At each sample after the first it first decrypts the next state that
<a href=\"modelica://EncDyn.Split.DuffingCloudUpdate\">DuffingCloudUpdate</a> computed from what it sent at
the sample before (scales 3 and 2), so it makes one update per sample: run it with a communication step
h = Ts, before the evaluator. The forcing time t_k = t_0 + k Ts is counted, not read from the clock. Keys
and key id: <a href=\"modelica://EncDyn.Cipher.PartialKeyHolder\">PartialKeyHolder</a>.</p>
</html>"));
end DuffingSensor;
