within EncDyn.Split;
block TeleopKeyHolderLocal "Key holder at the local (master) site of the split teleoperation"
  extends EncDyn.Cipher.PartialKeyHolder(lambda=128, rhoPrime=32);
  extends PartialTeleopWire;
  parameter Real mm(unit="kg") = 0.8 "Local (master) mass m_m";
  parameter Real mms(unit="kg") = 0.5 "Apparent mass m_ms both arms are given";
  parameter Real mu_m(unit="N") = 0.1 "Local friction mu_m";
  parameter Real kp(unit="N/m") = 300 "Position coupling gain k_p";
  parameter Real kd(unit="N.s/m") = 12 "Velocity coupling gain k_d";
  parameter Real cf = 0.9 "Friction compensation factor";
  parameter Real Ts(unit="s", min=0) = 0.004 "Sample time T_s";
  input Real xm(unit="m", start=0) "Position x of the local plant";
  input Real vm(unit="m/s", start=0) "Velocity v of the local plant";
  input Real am(unit="m/s2", start=0) "Acceleration a of the local plant";
  input Integer ctau[wireLimbs](each start=0) "tau_m, scale 2, from TeleopControllerCloud";
  output Real tau(unit="N", start=0, fixed=true) "The decrypted force command tau_m for the local plant";
  output Integer cxm[wireLimbs](each start=0, each fixed=true) "Enc_1(xm)";
  output Integer cvm[wireLimbs](each start=0, each fixed=true) "Enc_1(vm)";
  output Integer cam[wireLimbs](each start=0, each fixed=true) "Enc_1(am)";
  output Integer csm[wireLimbs](each start=0, each fixed=true) "Enc_1(sign(vm)), -1/0/+1";
  parameter Integer cgm[wireLimbs](each fixed=false)
    "Enc_1(mm - mms), encrypted once at initialization (a calculated parameter: the evaluator's parameter cgm)";
  parameter Integer ckp[wireLimbs](each fixed=false)
    "Enc_1(kp), encrypted once at initialization (a calculated parameter: the evaluator's parameter ckp)";
  parameter Integer ckd[wireLimbs](each fixed=false)
    "Enc_1(kd), encrypted once at initialization (a calculated parameter: the evaluator's parameter ckd)";
  parameter Integer cfm[wireLimbs](each fixed=false)
    "Enc_1(cf mu_m), encrypted once at initialization (a calculated parameter: the evaluator's parameter cfm)";
protected
  Boolean trigger = sample(0.5*Ts, Ts) "Samples at t = (k + 1/2) Ts";
initial algorithm
  // the gains cross once: the evaluator takes them as parameters before its initialization ends
  cgm := EncDyn.Cipher.encryptToWire(ctx, mm - mms, 1, wireLimbs);
  ckp := EncDyn.Cipher.encryptToWire(ctx, kp, 1, wireLimbs);
  ckd := EncDyn.Cipher.encryptToWire(ctx, kd, 1, wireLimbs);
  cfm := EncDyn.Cipher.encryptToWire(ctx, cf*mu_m, 1, wireLimbs);
algorithm
  when {initial(), trigger} then
    // At initialization the command is decrypted only once one has arrived.
    if not initial() or EncDyn.Cipher.received(ctau) then
      tau := EncDyn.Cipher.decryptFromWire(ctx, ctau);
    end if;
    cxm := EncDyn.Cipher.encryptToWire(ctx, xm, 1, wireLimbs);
    cvm := EncDyn.Cipher.encryptToWire(ctx, vm, 1, wireLimbs);
    cam := EncDyn.Cipher.encryptToWire(ctx, am, 1, wireLimbs);
    csm := EncDyn.Cipher.encryptToWire(ctx, sign(vm), 1, wireLimbs);
    (overflowPlaintext, overflowNoise, overflowEvents, maxPlaintextBits, maxNoiseBits,
      unclassifiedDecryptions) :=
      EncDyn.Cipher.diagnostics(ctx);
  end when;
  annotation (Documentation(info="<html>
<p>At initialization and at every sample it decrypts the command <code>ctau</code> that
<a href=\"modelica://EncDyn.Split.TeleopControllerCloud\">TeleopControllerCloud</a> computed (at initialization
only once one has arrived; until then <code>tau</code> = 0) and sends, each freshly encrypted at scale 1,
xm, vm, am, sign(vm); the local gains mm - mms, kp, kd, cf mu_m it encrypts once, at initialization, into
calculated parameters that the evaluator takes as its parameters: the encodings of
<a href=\"modelica://EncDyn.Controllers.TeleopEncrypted\">TeleopEncrypted</a>, so that the evaluator computes
eqs. (8)-(9) with the same values, while only the signals cross at every sample. The diagnostics count the decryptions of the command:
an overflow is found here. Keys and key id: <a href=\"modelica://EncDyn.Cipher.PartialKeyHolder\">PartialKeyHolder</a>.</p>
</html>"));
end TeleopKeyHolderLocal;
