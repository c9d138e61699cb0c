within EncDyn.Split;
pure function teleopControllerCloud "Eqs. (8)-(9) on the key holders' ciphertexts, with the public context only"
  import EncDyn.Cipher.nLimbs;
  import EncDyn.Cipher.Evaluator.{PublicContext, unpack, pack, add, sub, mul};
  input PublicContext pub;
  input Integer cxm[:] "Enc_1(xm)";
  input Integer cvm[:] "Enc_1(vm)";
  input Integer cam[:] "Enc_1(am)";
  input Integer csm[:] "Enc_1(sign(vm))";
  input Integer cgm[:] "Enc_1(mm - mms)";
  input Integer ckp[:] "Enc_1(kp)";
  input Integer ckd[:] "Enc_1(kd)";
  input Integer cfm[:] "Enc_1(cf mu_m)";
  input Integer cxs[:] "Enc_1(xs)";
  input Integer cvs[:] "Enc_1(vs)";
  input Integer cas[:] "Enc_1(as)";
  input Integer css[:] "Enc_1(sign(vs))";
  input Integer cgs[:] "Enc_1(ms - mms)";
  input Integer cfs[:] "Enc_1(cf mu_s)";
  input Boolean seedSignDefect "true: tau_s takes sign(vm), as the seed code";
  input Integer wireLimbs "Length of the wire arrays";
  output Integer ctau_m[wireLimbs] "Enc_2(tau_m), eq. (8)";
  output Integer ctau_s[wireLimbs] "Enc_2(tau_s), eq. (9)";
protected
  Integer xm[nLimbs] = unpack(pub, cxm);
  Integer vm[nLimbs] = unpack(pub, cvm);
  Integer xs[nLimbs] = unpack(pub, cxs);
  Integer vs[nLimbs] = unpack(pub, cvs);
  Integer kp[nLimbs] = unpack(pub, ckp);
  Integer kd[nLimbs] = unpack(pub, ckd);
  Integer sm[nLimbs] = unpack(pub, csm);
  Integer ss[nLimbs] = unpack(pub, css);
  Integer sgnS[nLimbs] = if seedSignDefect then sm else ss "The sign tau_s compensates friction with";
algorithm
  ctau_m := pack(pub,
    add(pub, add(pub, add(pub, mul(pub, unpack(pub, cgm), unpack(pub, cam)), mul(pub, kp, sub(pub, xs, xm))),
                 mul(pub, kd, sub(pub, vs, vm))),
             mul(pub, unpack(pub, cfm), sm)), wireLimbs);
  ctau_s := pack(pub,
    add(pub, add(pub, add(pub, mul(pub, unpack(pub, cgs), unpack(pub, cas)), mul(pub, kp, sub(pub, xm, xs))),
                 mul(pub, kd, sub(pub, vm, vs))),
             mul(pub, unpack(pub, cfs), sgnS)), wireLimbs);
  annotation (Documentation(info="<html>
<p>With Enc the key holders' encryptions at scale 1 (all that arrives here):</p>
<pre>Enc(tau_m) = Enc(mm - mms) Enc(am) + Enc(kp) (Enc(xs) - Enc(xm)) + Enc(kd) (Enc(vs) - Enc(vm))
           + Enc(cf mu_m) Enc(sign vm)                                              (scale 2)
Enc(tau_s) = the same with m and s exchanged (sign(vm) with seedSignDefect)</pre>
<p>The operations of <a href=\"modelica://EncDyn.Controllers.teleopForceEncrypted\">teleopForceEncrypted</a>
in the order of the native TeleopControllerCloud, on the public context: no plaintext gain, no encryption, no
decryption. Pure: see <a href=\"modelica://EncDyn.Cipher.Evaluator\">EncDyn.Cipher.Evaluator</a>.</p>
</html>"));
end teleopControllerCloud;
