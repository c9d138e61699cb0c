within EncDyn.Controllers;
impure function teleopForceEncrypted "One actuator force of eqs. (8)-(9) in ciphertext"
  import EncDyn.Cipher.{nLimbs, encrypt, decrypt, add, sub, mul};
  input EncDyn.Cipher.Context ctx;
  input Integer cGain[nLimbs] "Enc(m - m_ms) of this side, scale 1";
  input Real kp;
  input Real kd;
  input Real friction "cf mu of this side";
  input Real acc "Acceleration of this side";
  input Real xOther "Position of the other side";
  input Real xOwn "Position of this side";
  input Real vOther "Velocity of the other side";
  input Real vOwn "Velocity of this side";
  input Real vFriction "Velocity whose sign the friction compensation takes: vOwn, or vOther for the seed code's defect";
  output Real tau "Decrypted force";
protected
  Integer verdict;
algorithm
  (tau, verdict) := decrypt(ctx,
    add(ctx,
      add(ctx, mul(ctx, cGain, encrypt(ctx, acc, 1)),
               mul(ctx, encrypt(ctx, kp, 1), sub(ctx, encrypt(ctx, xOther, 1), encrypt(ctx, xOwn, 1)))),
      add(ctx, mul(ctx, encrypt(ctx, kd, 1), sub(ctx, encrypt(ctx, vOther, 1), encrypt(ctx, vOwn, 1))),
               mul(ctx, encrypt(ctx, friction, 1), encrypt(ctx, sign(vFriction), 1)))));
  annotation (Documentation(info="<html>
<p>With Enc(y) the encryption at scale 1 (m = round(y / Delta)):</p>
<pre>Enc(tau) = Enc(m - m_ms) Enc(a) + Enc(kp) (Enc(x_other) - Enc(x_own))
         + Enc(kd) (Enc(v_other) - Enc(v_own)) + Enc(cf mu) Enc(sign(v_f))        (scale 2)</pre>
<p>Degree 2, as in the paper. v_f is v_own (eqs. (8)-(9)), or the local velocity in the remote force
when <code>seedSignDefect</code> reproduces the seed code. sign(v) is taken on the plaintext measurement, where the plant encrypts it;
the differences are computed homomorphically. The decryption verdict is counted in the context statistics.
The mass gain comes encrypted: Enc(m - m_ms), or with the block's <code>seedProfile</code> Enc(m) + Enc(-m_ms)
(7 monomials instead of 6).</p>
</html>"));
end teleopForceEncrypted;
