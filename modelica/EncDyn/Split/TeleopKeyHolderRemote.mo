within EncDyn.Split;
block TeleopKeyHolderRemote "Key holder at the remote (slave) site of the split teleoperation"
  extends EncDyn.Cipher.PartialKeyHolder(lambda=128, rhoPrime=32);
  extends PartialTeleopWire;
  parameter Real ms(unit="kg") = 3 "Remote (slave) mass m_s";
  parameter Real mms(unit="kg") = 0.5 "Apparent mass m_ms both arms are given";
  parameter Real mu_s(unit="N") = 0.5 "Remote friction mu_s";
  parameter Real cf = 0.9 "Friction compensation factor";
  parameter Real Ts(unit="s", min=0) = 0.004 "Sample time T_s";
  input Real xs(unit="m", start=0) "Position x of the remote plant";
  input Real vs(unit="m/s", start=0) "Velocity v of the remote plant";
  input Real as(unit="m/s2", start=0) "Acceleration a of the remote plant";
  input Integer ctau[wireLimbs](each start=0) "tau_s, scale 2, from TeleopControllerCloud";
  output Real tau(unit="N", start=0, fixed=true) "The decrypted force command tau_s for the remote plant";
  output Integer cxs[wireLimbs](each start=0, each fixed=true) "Enc_1(xs)";
  output Integer cvs[wireLimbs](each start=0, each fixed=true) "Enc_1(vs)";
  output Integer cas[wireLimbs](each start=0, each fixed=true) "Enc_1(as)";
  output Integer css[wireLimbs](each start=0, each fixed=true) "Enc_1(sign(vs)), -1/0/+1";
  parameter Integer cgs[wireLimbs](each fixed=false)
    "Enc_1(ms - mms), encrypted once at initialization (a calculated parameter: the evaluator's parameter cgs)";
  parameter Integer cfs[wireLimbs](each fixed=false)
    "Enc_1(cf mu_s), encrypted once at initialization (a calculated parameter: the evaluator's parameter cfs)";
protected
  Boolean trigger = sample(0.5*Ts, Ts) "Samples at t = (k + 1/2) Ts";
initial algorithm
  // the gains cross once: the evaluator takes them as parameters before its initialization ends
  cgs := EncDyn.Cipher.encryptToWire(ctx, ms - mms, 1, wireLimbs);
  cfs := EncDyn.Cipher.encryptToWire(ctx, cf*mu_s, 1, wireLimbs);
algorithm
  when {initial(), trigger} then
    // At initialization the command is decrypted only once one has arrived.
    if not initial() or EncDyn.Cipher.received(ctau) then
      tau := EncDyn.Cipher.decryptFromWire(ctx, ctau);
    end if;
    cxs := EncDyn.Cipher.encryptToWire(ctx, xs, 1, wireLimbs);
    cvs := EncDyn.Cipher.encryptToWire(ctx, vs, 1, wireLimbs);
    cas := EncDyn.Cipher.encryptToWire(ctx, as, 1, wireLimbs);
    css := EncDyn.Cipher.encryptToWire(ctx, sign(vs), 1, wireLimbs);
    (overflowPlaintext, overflowNoise, overflowEvents, maxPlaintextBits, maxNoiseBits,
      unclassifiedDecryptions) :=
      EncDyn.Cipher.diagnostics(ctx);
  end when;
  annotation (Documentation(info="<html>
<p>The remote counterpart of <a href=\"modelica://EncDyn.Split.TeleopKeyHolderLocal\">TeleopKeyHolderLocal</a>:
it decrypts <code>ctau</code> (tau_s) and sends Enc_1 of xs, vs, as, sign(vs); the remote gains
ms - mms and cf mu_s are calculated parameters, encrypted once at initialization (the coupling gains kp, kd
come from the local key holder).</p>
</html>"));
end TeleopKeyHolderRemote;
