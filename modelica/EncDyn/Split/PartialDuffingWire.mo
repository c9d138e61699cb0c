within EncDyn.Split;
partial block PartialDuffingWire "Length of the ciphertext variables of the split Duffing system"
protected
  constant Integer wireLimbs = 63
    "Integers of every ciphertext variable (name[1]..name[63]): 4 header + 57 value limbs at lambda = 256, rhoPrime = 36, and room for a small shadow";
  annotation (Documentation(info="<html>
<p>Extended by both models of the split Duffing system, so that their ciphertext variables have one length,
that of the native FMUs (<code>wireLimbs</code> there).</p>
</html>"));
end PartialDuffingWire;
