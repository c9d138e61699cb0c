within EncDyn.Cipher;
impure function diagnostics "The diagnostics outputs of the FMU contract, from the context statistics"
  input Context ctx;
  output Integer overflowPlaintext;
  output Integer overflowNoise;
  output Integer overflowEvents;
  output Integer maxPlaintextBits;
  output Integer maxNoiseBits;
  output Integer unclassifiedDecryptions "Decryptions with verdict unknown: not checked, so not in overflowEvents";
algorithm
  overflowPlaintext := stat(ctx, STAT_PLAINTEXT_OVERFLOWS);
  overflowNoise := stat(ctx, STAT_NOISE_OVERFLOWS);
  overflowEvents := overflowPlaintext + overflowNoise;
  maxPlaintextBits := stat(ctx, STAT_MAX_PLAINTEXT_BITS);
  maxNoiseBits := stat(ctx, STAT_MAX_NOISE_BITS);
  unclassifiedDecryptions := stat(ctx, STAT_UNCLASSIFIED);
  annotation (Documentation(info="<html>
<p>Reads the cumulative statistics of the context (<a href=\"modelica://EncDyn.Cipher.stat\">stat</a>).
Impure because they change as the context is used.</p>
</html>"));
end diagnostics;
