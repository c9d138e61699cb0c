within EncDyn.Plants;
impure function duffingParametersEncrypted "The parameter ciphertexts of DuffingEncrypted"
  import EncDyn.Cipher.{nLimbs, encrypt};
  input EncDyn.Cipher.Context ctx;
  input Boolean seedProfile "The seed authors' scales and forcing";
  input Real alpha;
  input Real beta;
  input Real delta;
  input Real gamma;
  input Real Ts;
  input Real resolution "Encoder resolution Delta (of ctx)";
  output Integer cp[6, nLimbs]
    "Enc(Ts), Enc(gamma) or Enc(1), Enc(-delta), Enc(-alpha), Enc(-beta), the seed profile's Enc(Ts) at scale 1";
algorithm
  cp[1, :] := encrypt(ctx, Ts, if seedProfile then 2 else 1);
  if not seedProfile then
    cp[2, :] := encrypt(ctx, gamma, 1);
  end if;
  cp[3, :] := encrypt(ctx, -delta, 1);
  cp[4, :] := encrypt(ctx, -alpha, 1);
  cp[5, :] := encrypt(ctx, -beta, 1);
  if seedProfile then
    // Enc(1): the integer round(1/Delta), labelled scale 2 so that a plaintext forcing at scale 1 times
    // it is a scale-2 term of a
    cp[2, :] := encrypt(ctx, floor(1/resolution + 0.5)*resolution^2, 2);
    // the position update takes Ts at scale 1
    cp[6, :] := encrypt(ctx, Ts, 1);
  else
    cp[6, :] := cp[1, :] "eqs. (3)-(5) take Enc(Ts) at scale 1 in both updates";
  end if;
  annotation (Documentation(info="<html>
<p>In the order of the native FMU (it fixes which noise draws each takes): Enc(Ts) (scale 1, seed profile
scale 2), Enc(gamma), Enc(-delta), Enc(-alpha), Enc(-beta), all at scale 1. The seed profile encrypts Enc(1)
instead of gamma: the integer round(1/Delta) at scale label 2, then Enc(Ts) at scale 1 for the position update.</p>
</html>"));
end duffingParametersEncrypted;
