within EncDyn.UsersGuide;
class OwnModels "Using EncDyn.Cipher in your own model"
  annotation (Documentation(info="<html>
<p>1. Give the model the cipher parameters and a context, most simply by extending
<a href=\"modelica://EncDyn.Cipher.PartialEncrypted\">EncDyn.Cipher.PartialEncrypted</a> (which also adds the
diagnostics outputs), or by declaring</p>
<pre>parameter EncDyn.Cipher.Context ctx = EncDyn.Cipher.Context(\"dyer\", 128, 1, 32, 0.005, 1, true);</pre>
<p>2. Compute in an <code>impure function</code> or in a when-statement of an algorithm section: all
functions taking the context are impure (see <a href=\"modelica://EncDyn.Cipher\">EncDyn.Cipher</a>), so they
cannot appear in continuous equations. Example, y = k u in ciphertext, sampled every Ts:</p>
<pre>algorithm
  when sample(0.5*Ts, Ts) then
    (y, verdict) := EncDyn.Cipher.decrypt(ctx,
      EncDyn.Cipher.mul(ctx, EncDyn.Cipher.encrypt(ctx, k, 1), EncDyn.Cipher.encrypt(ctx, u, 1)));
  end when;</pre>
<p>3. Keep track of scales: <code>encrypt(ctx, x, s)</code> encodes m = round(x / resolution^s);
<code>mul</code> adds the scales of its operands, <code>add</code>/<code>sub</code> need equal scales (encrypt a
constant at the scale of the term it is added to), <code>mulInt</code> keeps the scale.</p>
<p>4. Read the overflow diagnosis with <code>stat(ctx, EncDyn.Cipher.STAT_PLAINTEXT_OVERFLOWS)</code> and
friends, or <a href=\"modelica://EncDyn.Cipher.diagnostics\">diagnostics</a>(ctx), after the computation of
the same sample (statements of one when-statement run in order).</p>
<p>5. Ciphertexts are <code>Integer[EncDyn.Cipher.nLimbs]</code>. Store them in discrete variables or pass
them between models as Integer arrays (they are standard FMI Integers), but never compute with the limbs.</p>
<p>A model using EncDyn.Cipher needs the built library in <code>EncDyn/Resources/Library/linux64</code> and
<code>cipher.h</code> in <code>EncDyn/Resources/Include</code>: <code>bash scripts/export_omc.sh</code> copies
them there (see <a href=\"modelica://EncDyn.UsersGuide.Export\">Export</a>).</p>
</html>"));
end OwnModels;
