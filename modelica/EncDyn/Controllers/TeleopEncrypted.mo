within EncDyn.Controllers;
block TeleopEncrypted "Teleoperation controller, eqs. (8)-(9), computed in ciphertext"
  extends PartialTeleop;
  extends EncDyn.Cipher.PartialEncrypted(lambda=128, rhoPrime=32);
  parameter Boolean seedProfile = false
    "true: the seed authors' encoding (mass gains as Enc(m) + Enc(-mms) in ciphertext, 7 monomials per tau; nu and lambda >= 31); false: eqs (8)-(9) as in the default";
  parameter Integer decode32 = 0
    "0: decode the exact decrypted integer; 1: through a 32-bit int, saturating at INT32_MIN/INT32_MAX as the seed code's Boost conversion; 2: through a 32-bit int with wrap-around";
protected
  Integer cgm[EncDyn.Cipher.nLimbs] "Enc(mm - mms), or with seedProfile Enc(mm) + Enc(-mms)";
  Integer cgs[EncDyn.Cipher.nLimbs] "Enc(ms - mms), or with seedProfile Enc(ms) + Enc(-mms)";
algorithm
  when initial() then
    assert(not seedProfile or (rhoPrime - rho >= 31 and lambda >= 31),
      "seedProfile: nu = rhoPrime - rho and lambda must both be >= 31 (the seed code's primes kappa and p come from a table that starts at 31 bits)");
    assert(decode32 >= 0 and decode32 <= 2,
      "parameter decode32: expected 0 (exact), 1 (int32, saturating as the seed code) or 2 (int32, wrapping)");
  end when;
  when {initial(), trigger} then
    if seedProfile then
      cgm := EncDyn.Cipher.add(ctx, EncDyn.Cipher.encrypt(ctx, mm, 1), EncDyn.Cipher.encrypt(ctx, -mms, 1));
      cgs := EncDyn.Cipher.add(ctx, EncDyn.Cipher.encrypt(ctx, ms, 1), EncDyn.Cipher.encrypt(ctx, -mms, 1));
    else
      cgm := EncDyn.Cipher.encrypt(ctx, mm - mms, 1);
      cgs := EncDyn.Cipher.encrypt(ctx, ms - mms, 1);
    end if;
    // decode32: the decrypted forces through the seed code's 32-bit int
    tau_m := EncDyn.Cipher.int32Decode(teleopForceEncrypted(ctx, cgm, kp, kd, cf*mu_m, am, xs, xm, vs, vm, vm),
      resolution^2, decode32);
    tau_s := EncDyn.Cipher.int32Decode(teleopForceEncrypted(ctx, cgs, kp, kd, cf*mu_s, as, xm, xs, vm, vs,
      if seedSignDefect then vm else vs), resolution^2, decode32);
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
