within EncDyn.Examples;
model DuffingComparison "Plaintext and encrypted Duffing oscillator side by side"
  EncDyn.Plants.Duffing plain "Floating-point reference";
  EncDyn.Plants.DuffingEncrypted encrypted(seed=1) "Encrypted, seeded (reproducible)";
  Real xError = encrypted.x - plain.x "Position error of the encrypted model";
  Real vError = encrypted.v - plain.v "Velocity error of the encrypted model";
  annotation (
    experiment(StartTime=0, StopTime=20, Interval=0.01),
    Documentation(info="<html>
<p>Both models run eqs. (3)-(5) with the same parameters (paper Fig. 4: alpha = delta = 1, beta = 0.04,
gamma = 0.1) and Ts = 10 ms; <code>xError</code>, <code>vError</code> show the quantization and cipher
error, and <code>encrypted.overflowEvents</code> counts decryptions that crossed a bound of eq. (1).
Lower <code>encrypted.resolution</code> or <code>encrypted.lambda</code> to see overflow.</p>
</html>"));
end DuffingComparison;
