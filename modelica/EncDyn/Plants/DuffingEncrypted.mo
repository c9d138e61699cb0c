within EncDyn.Plants;
block DuffingEncrypted "Duffing oscillator, eqs. (3)-(5) computed in ciphertext"
  extends PartialDuffing;
  parameter Boolean seedProfile = false
    "true: the seed authors' choices (forcing gamma sin(omega t + omega pi/2); encrypted: Ts at scale 2 in the v update and 1 in the x update, v at scale 4, x at scale 2, nu and lambda >= 31); false: eqs. (2)-(5)";
  extends EncDyn.Cipher.PartialEncrypted(lambda=256, rhoPrime=36);
  parameter Boolean reencryptParameters = false
    "true: the parameters are encrypted afresh at every update, as a deployment streaming them would; false: once per run";
  parameter Integer decode32 = 0
    "0: decode the exact decrypted integer; 1: through a 32-bit int, saturating at INT32_MIN/INT32_MAX as the seed code's Boost conversion; 2: through a 32-bit int with wrap-around";
protected
  Integer cp[6, EncDyn.Cipher.nLimbs]
    "Enc(Ts), Enc(gamma) (seed profile: Enc(1)), Enc(-delta), Enc(-alpha), Enc(-beta), the seed profile's Enc(Ts) at scale 1";
algorithm
  when initial() then
    assert(not seedProfile or (rhoPrime - rho >= 31 and lambda >= 31),
      "seedProfile: nu = rhoPrime - rho and lambda must both be >= 31 (the seed code's primes kappa and p come from a table that starts at 31 bits)");
    assert(decode32 >= 0 and decode32 <= 2,
      "parameter decode32: expected 0 (exact), 1 (int32, saturating as the seed code) or 2 (int32, wrapping)");
    cp := duffingParametersEncrypted(ctx, seedProfile, alpha, beta, delta, gamma, Ts, resolution);
  end when;
  when sample(0.5*Ts, Ts) then
    if reencryptParameters then
      cp := duffingParametersEncrypted(ctx, seedProfile, alpha, beta, delta, gamma, Ts, resolution);
    end if;
    if seedProfile then
      (x, v) := duffingUpdateSeedEncrypted(ctx, resolution, cp[1, :], cp[6, :], cp[2, :], cp[3, :], cp[4, :],
        cp[5, :], x, v, gamma*sin(omega*(t0 + k*Ts) + omega*pi/2));
    else
      (x, v) := duffingUpdateEncrypted(ctx, cp[1, :], cp[2, :], cp[3, :], cp[4, :], cp[5, :], x, v,
        cos(omega*(t0 + k*Ts)));
    end if;
    x := EncDyn.Cipher.int32Decode(x, resolution^2, decode32);
    v := EncDyn.Cipher.int32Decode(v, resolution^(if seedProfile then 4 else 3), decode32);
    k := k + 1;
    (overflowPlaintext, overflowNoise, overflowEvents, maxPlaintextBits, maxNoiseBits,
      unclassifiedDecryptions) :=
      EncDyn.Cipher.diagnostics(ctx);
  end when;
  annotation (Documentation(info="<html>
<p>The update of <a href=\"modelica://EncDyn.Plants.Duffing\">Duffing</a> with the parameters, the state and
the forcing in ciphertext, as in Fig. 2 of the seed paper: see
<a href=\"modelica://EncDyn.Plants.duffingUpdateEncrypted\">duffingUpdateEncrypted</a>. The state x, v is
observed in plaintext (decrypted after each update, encrypted again for the next), as in the paper.</p>
<p>The parameters are encrypted once, at initialization, or with <code>reencryptParameters</code> before every
update (<a href=\"modelica://EncDyn.Plants.duffingParametersEncrypted\">duffingParametersEncrypted</a>).
With <code>seedProfile</code> the update is the seed authors' variant (Ts at scale 2 in the velocity update and 1
in the position update, the forcing a plaintext input times Enc(1)), and keys below 31 bits are refused.
<code>decode32</code> passes the decrypted state through the seed code's 32-bit int
(<a href=\"modelica://EncDyn.Cipher.int32Decode\">int32Decode</a>).</p>
<p>The statements of the when-clause run in order: the forcing uses k before it is incremented
(t_k = t_0 + k Ts), and the diagnostics read the statistics after the update of the same sample.</p>
</html>"));
end DuffingEncrypted;
