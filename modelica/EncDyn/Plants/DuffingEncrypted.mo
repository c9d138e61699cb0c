within EncDyn.Plants;
block DuffingEncrypted "Duffing oscillator, eqs. (3)-(5) computed in ciphertext"
  extends PartialDuffing;
  extends EncDyn.Cipher.PartialEncrypted(lambda=256, rhoPrime=36);
algorithm
  when sample(0.5*Ts, Ts) then
    (x, v) := duffingUpdateEncrypted(ctx, alpha, beta, delta, gamma, Ts, x, v, cos(omega*(t0 + k*Ts)));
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
<p>The statements of the when-clause run in order: the forcing uses k before it is incremented
(t_k = t_0 + k Ts), and the diagnostics read the statistics after the update of the same sample.</p>
</html>"));
end DuffingEncrypted;
