within EncDyn.Plants;
impure function duffingUpdateEncrypted "One update of eqs. (3)-(5) in ciphertext"
  import EncDyn.Cipher.{nLimbs, encrypt, decrypt, add, mul};
  input EncDyn.Cipher.Context ctx;
  input Integer cTs[nLimbs] "Enc(Ts), scale 1";
  input Integer cGamma[nLimbs] "Enc(gamma), scale 1";
  input Integer cNDelta[nLimbs] "Enc(-delta), scale 1";
  input Integer cNAlpha[nLimbs] "Enc(-alpha), scale 1";
  input Integer cNBeta[nLimbs] "Enc(-beta), scale 1";
  input Real x "x_k";
  input Real v "v_k";
  input Real F "cos(omega t_k)";
  output Real xNext "x_(k+1)";
  output Real vNext "v_(k+1)";
protected
  Integer cx[nLimbs] = encrypt(ctx, x, 1);
  Integer cv[nLimbs] = encrypt(ctx, v, 1);
  Integer ca[nLimbs] "Enc(a_k), scale 2";
  Integer verdict;
algorithm
  ca := add(ctx,
          add(ctx, mul(ctx, cGamma, encrypt(ctx, F, 1)), mul(ctx, cNDelta, cv)),
          add(ctx, mul(ctx, cNAlpha, cx), mul(ctx, cNBeta, encrypt(ctx, x^3, 1))));
  (vNext, verdict) := decrypt(ctx, add(ctx, mul(ctx, cTs, ca), encrypt(ctx, v, 3)));
  (xNext, verdict) := decrypt(ctx, add(ctx, mul(ctx, cTs, cv), encrypt(ctx, x, 2)));
  annotation (Documentation(info="<html>
<p>With Enc(y, k) the encryption of y at scale k (m = round(y / Delta^k)), and the parameter ciphertexts of
<a href=\"modelica://EncDyn.Plants.duffingParametersEncrypted\">duffingParametersEncrypted</a>:</p>
<pre>Enc(a_k)     = Enc(gamma,1) Enc(F,1) + Enc(-delta,1) Enc(v_k,1) + Enc(-alpha,1) Enc(x_k,1)
             + Enc(-beta,1) Enc(x_k^3,1)                                  (scale 2, eq. 3)
Enc(v_(k+1)) = Enc(Ts,1) Enc(a_k) + Enc(v_k,3)                           (scale 3, eq. 4)
Enc(x_(k+1)) = Enc(Ts,1) Enc(v_k,1) + Enc(x_k,2)                         (scale 2, eq. 5)</pre>
<p>x_k^3 is encoded as one value (the paper's choice; the degree of the polynomial is 3 through the scale of
the velocity update). Constants added to a product are encrypted at the scale of that product. Both results
are decrypted; the verdicts are counted in the context statistics (they are read by the caller through
<a href=\"modelica://EncDyn.Cipher.diagnostics\">diagnostics</a>). The seed authors' variant is
<a href=\"modelica://EncDyn.Plants.duffingUpdateSeedEncrypted\">duffingUpdateSeedEncrypted</a>.</p>
</html>"));
end duffingUpdateEncrypted;
