within EncDyn.Split;
block TeleopControllerCloud "Keyless evaluator of the split teleoperation: eqs. (8)-(9) on ciphertext inputs to ciphertext outputs"
  extends EncDyn.Cipher.Evaluator.PartialEvaluator;
  extends PartialTeleopWire;
  parameter Real Ts(unit="s", min=0) = 0.004 "Sample time T_s";
  parameter Boolean seedSignDefect = false
    "true: tau_s compensates friction with sign(vm), as the paper's seed code does (kept to measure that defect); false: sign(vs), eq. (9)";
  input Integer cxm[wireLimbs](each start=0) "Enc_1(xm), from TeleopKeyHolderLocal";
  input Integer cvm[wireLimbs](each start=0) "Enc_1(vm), from TeleopKeyHolderLocal";
  input Integer cam[wireLimbs](each start=0) "Enc_1(am), from TeleopKeyHolderLocal";
  input Integer csm[wireLimbs](each start=0) "Enc_1(sign(vm)), -1/0/+1, from TeleopKeyHolderLocal";
  parameter Integer cgm[wireLimbs] = fill(0, wireLimbs)
    "Enc_1(mm - mms), a parameter set at initialization from the calculated parameter of TeleopKeyHolderLocal";
  parameter Integer ckp[wireLimbs] = fill(0, wireLimbs)
    "Enc_1(kp), a parameter set at initialization from the calculated parameter of TeleopKeyHolderLocal";
  parameter Integer ckd[wireLimbs] = fill(0, wireLimbs)
    "Enc_1(kd), a parameter set at initialization from the calculated parameter of TeleopKeyHolderLocal";
  parameter Integer cfm[wireLimbs] = fill(0, wireLimbs)
    "Enc_1(cf mu_m), a parameter set at initialization from the calculated parameter of TeleopKeyHolderLocal";
  input Integer cxs[wireLimbs](each start=0) "Enc_1(xs), from TeleopKeyHolderRemote";
  input Integer cvs[wireLimbs](each start=0) "Enc_1(vs), from TeleopKeyHolderRemote";
  input Integer cas[wireLimbs](each start=0) "Enc_1(as), from TeleopKeyHolderRemote";
  input Integer css[wireLimbs](each start=0) "Enc_1(sign(vs)), -1/0/+1, from TeleopKeyHolderRemote";
  parameter Integer cgs[wireLimbs] = fill(0, wireLimbs)
    "Enc_1(ms - mms), a parameter set at initialization from the calculated parameter of TeleopKeyHolderRemote";
  parameter Integer cfs[wireLimbs] = fill(0, wireLimbs)
    "Enc_1(cf mu_s), a parameter set at initialization from the calculated parameter of TeleopKeyHolderRemote";
  output Integer ctau_m[wireLimbs](each start=0, each fixed=true) "tau_m, scale 2, to TeleopKeyHolderLocal";
  output Integer ctau_s[wireLimbs](each start=0, each fixed=true) "tau_s, scale 2, to TeleopKeyHolderRemote";
protected
  Boolean trigger = sample(0.5*Ts, Ts) "Samples at t = (k + 1/2) Ts";
algorithm
  when {initial(), trigger} then
    if EncDyn.Cipher.received(cat(1, cxm, cvm, cam, csm, cgm, ckp, ckd, cfm, cxs, cvs, cas, css, cgs, cfs)) then
      (ctau_m, ctau_s) := teleopControllerCloud(pub, cxm, cvm, cam, csm, cgm, ckp, ckd, cfm, cxs, cvs, cas, css,
        cgs, cfs, seedSignDefect, wireLimbs);
    end if;
    refusedCalls := EncDyn.Cipher.Evaluator.refusedCalls(pub);
  end when;
  annotation (Documentation(info="<html>
<p>Evaluates <a href=\"modelica://EncDyn.Split.teleopControllerCloud\">teleopControllerCloud</a> at
initialization and at every <code>sample(Ts/2, Ts)</code> event from the ciphertexts held since the
communication point before it, as <a href=\"modelica://EncDyn.Controllers.TeleopEncrypted\">TeleopEncrypted</a>
does with plaintexts; its outputs stay 0 while nothing has arrived. The gains are ciphertext parameters,
set once before initialization ends from the key holders' calculated parameters (they cross the wire once,
not with every sample), so this model has no plaintext gain and no secret: its only key material is
<code>publicFile</code> (<a href=\"modelica://EncDyn.Cipher.Evaluator.PartialEvaluator\">PartialEvaluator</a>).</p>
</html>"));
end TeleopControllerCloud;
