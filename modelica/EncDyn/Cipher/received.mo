within EncDyn.Cipher;
pure function received "Whether a wire array holds a ciphertext: some limb is not 0"
  input Integer w[:] "Wire array";
  output Boolean r "false while nothing has arrived (every limb still at its start value 0)";
algorithm
  r := max(w) > 0 or min(w) < 0;
  annotation (Documentation(info="<html>
<p>A ciphertext input of a split model starts at 0 in every limb; a ciphertext never has a 0 header (limb 1
holds the magic number), so an all-zero array means that nothing has arrived yet. The split models then keep
their outputs, as the native FMUs do. Pure: no context, no external call.</p>
</html>"));
end received;
