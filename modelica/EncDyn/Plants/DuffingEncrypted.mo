within EncDyn.Plants;
block DuffingEncrypted "Duffing oscillator, eqs. (3)-(5) computed in ciphertext"
  extends PartialDuffing;
  parameter Boolean seedProfile = false
    "true: the seed authors' choices (forcing gamma sin(omega t + omega pi/2); encrypted: Ts at scale 2, v at scale 4, x at scale 3, nu and lambda >= 31); false: eqs. (2)-(5)";
  extends EncDyn.Cipher.PartialEncrypted(lambda=256, rhoPrime=36);
  parameter Boolean reencryptParameters = false
    "true: the parameters are encrypted afresh at every update, as a deployment streaming them would; false: once per run";
protected
  Integer cp[5, EncDyn.Cipher.nLimbs]
    "Enc(Ts), Enc(gamma) (seed profile: Enc(1)), Enc(-delta), Enc(-alpha), Enc(-beta)";
algorithm
  when initial() then
    assert(not seedProfile or (rhoPrime - rho >= 31 and lambda >= 31),
      "seedProfile: nu = rhoPrime - rho and lambda must both be >= 31 (the seed code's primes kappa and p come from a table that starts at 31 bits)");
    cp := duffingParametersEncrypted(ctx, seedProfile, alpha, beta, delta, gamma, Ts, resolution);
  end when;
  when sample(0.5*Ts, Ts) then
    if reencryptParameters then
      cp := duffingParametersEncrypted(ctx, seedProfile, alpha, beta, delta, gamma, Ts, resolution);
    end if;
    if seedProfile then
      (x, v) := duffingUpdateSeedEncrypted(ctx, resolution, cp[1, :], cp[2, :], cp[3, :], cp[4, :], cp[5, :],
        x, v, gamma*sin(omega*(t0 + k*Ts) + omega*pi/2));
    else
      (x, v) := duffingUpdateEncrypted(ctx, cp[1, :], cp[2, :], cp[3, :], cp[4, :], cp[5, :], x, v,
        cos(omega*(t0 + k*Ts)));
    end if;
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
With <code>seedProfile</code> the update is the seed authors' variant (Ts at scale 2, the forcing a plaintext
input times Enc(1)), and keys below 31 bits are refused.</p>
<p>The statements of the when-clause run in order: the forcing uses k before it is incremented
(t_k = t_0 + k Ts), and the diagnostics read the statistics after the update of the same sample.</p>
</html>"));
end DuffingEncrypted;
