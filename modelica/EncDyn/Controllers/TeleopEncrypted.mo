within EncDyn.Controllers;
block TeleopEncrypted "Teleoperation controller, eqs. (8)-(9), computed in ciphertext"
  extends PartialTeleop;
  extends EncDyn.Cipher.PartialEncrypted(lambda=128, rhoPrime=32);
algorithm
  when {initial(), trigger} then
    tau_m := teleopForceEncrypted(ctx, mm - mms, kp, kd, cf*mu_m, am, xs, xm, vs, vm, vm);
    tau_s := teleopForceEncrypted(ctx, ms - mms, kp, kd, cf*mu_s, as, xm, xs, vm, vs,
      if seedSignDefect then vm else vs);
    (overflowPlaintext, overflowNoise, overflowEvents, maxPlaintextBits, maxNoiseBits,
      unclassifiedDecryptions) :=
      EncDyn.Cipher.diagnostics(ctx);
  end when;
  annotation (Documentation(info="<html>
<p>Eqs. (8)-(9) with the gains and the plant signals in ciphertext; see
<a href=\"modelica://EncDyn.Controllers.teleopForceEncrypted\">teleopForceEncrypted</a>. The torques are
decrypted and held until the next sample. The diagnostics are read after both torques of the same sample.</p>
</html>"));
end TeleopEncrypted;
