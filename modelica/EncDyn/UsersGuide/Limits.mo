within EncDyn.UsersGuide;
class Limits "Key sizes, tool behaviour and what has been tested"
  annotation (Documentation(info="<html>
<p><b>Key size.</b> <code>EncDyn.Cipher.nLimbs</code> = 517 holds ciphertexts with a modulus of up to 8192
bits: dyer with lambda^2/rhoPrime up to about 8192 (e.g. lambda = 256 with rhoPrime &gt;= 8), paillier with
N up to 4096 bits. Larger keys are refused when the context is created, by name.</p>
<p><b>Limbs.</b> OpenModelica passes Integer arrays to C as 32-bit <code>int*</code>, the limb width of
<code>cipher.h</code>; Modelica code never computes with limbs.</p>
<p><b>Constructor.</b> OpenModelica may construct an external object more than once during initialization.
Key generation is deterministic when seeded, so the result does not depend on it; it costs one key
generation each time (milliseconds to a fraction of a second at lambda = 256).</p>
<p><b>Tested.</b> Without OpenModelica: every file parses and resolves with the rumoca front end, purity is
declared on every external function, the FMU models declare the contract variables of the native FMUs, the
external declarations match the glue header and the glue calls cipher.h in the documented order, and the
generated omc script contains the exact export calls. Nothing has been run in omc on the machines where
EncDyn was written; a cross-check test (pytest marker <code>omc</code>) builds the FMUs and compares them with
the native ones wherever omc is installed.</p>
</html>"));
end Limits;
