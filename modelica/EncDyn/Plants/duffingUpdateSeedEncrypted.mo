within EncDyn.Plants;
impure function duffingUpdateSeedEncrypted "One update in ciphertext with the seed authors' scales and forcing"
  import EncDyn.Cipher.{nLimbs, encrypt, decrypt, add, mul, mulInt};
  input EncDyn.Cipher.Context ctx;
  input Real resolution "Encoder resolution Delta (of ctx)";
  input Integer cTs[nLimbs] "Enc(Ts), scale 2 (the velocity update)";
  input Integer cTs1[nLimbs] "Enc(Ts), scale 1 (the position update)";
  input Integer cOne[nLimbs] "Enc(1): the integer round(1/Delta), labelled scale 2";
  input Integer cNDelta[nLimbs] "Enc(-delta), scale 1";
  input Integer cNAlpha[nLimbs] "Enc(-alpha), scale 1";
  input Integer cNBeta[nLimbs] "Enc(-beta), scale 1";
  input Real x "x_k";
  input Real v "v_k";
  input Real F "gamma sin(omega t_k + omega pi/2), a plaintext input";
  output Real xNext "x_(k+1), decrypted at scale 2";
  output Real vNext "v_(k+1), decrypted at scale 4";
protected
  Integer cx[nLimbs] = encrypt(ctx, x, 1);
  Integer cv[nLimbs] = encrypt(ctx, v, 1);
  Integer ca[nLimbs] "Enc(a_k), scale 2";
  Integer verdict;
algorithm
  ca := add(ctx,
          add(ctx, mulInt(ctx, cOne, integer(floor(abs(F)/resolution + 0.5))*integer(sign(F))),
                   mul(ctx, cNDelta, cv)),
          add(ctx, mul(ctx, cNAlpha, cx), mul(ctx, cNBeta, encrypt(ctx, x^3, 1))));
  (vNext, verdict) := decrypt(ctx, add(ctx, mul(ctx, cTs, ca), encrypt(ctx, v, 4)));
  (xNext, verdict) := decrypt(ctx, add(ctx, mul(ctx, cTs1, cv), encrypt(ctx, x, 2)));
  annotation (Documentation(info="<html>
<p>The seed authors' step (DuffingEncrypted with <code>seedProfile</code>): the forcing is quantized in plaintext,
round(F/Delta) at scale 1 (ties away from zero), and multiplied into Enc(1) with mulInt; Enc(Ts) is at
scale 2 in the velocity update and at scale 1 in the position update (the seed's Dyer.cpp), so</p>
<pre>Enc(a_k)     = round(F/Delta) Enc(1) + Enc(-delta,1) Enc(v_k,1) + Enc(-alpha,1) Enc(x_k,1)
             + Enc(-beta,1) Enc(x_k^3,1)                                  (scale 2)
Enc(v_(k+1)) = Enc(Ts,2) Enc(a_k) + Enc(v_k,4)                           (scale 4)
Enc(x_(k+1)) = Enc(Ts,1) Enc(v_k,1) + Enc(x_k,2)                         (scale 2)</pre>
</html>"));
end duffingUpdateSeedEncrypted;
