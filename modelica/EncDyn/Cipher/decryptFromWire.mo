within EncDyn.Cipher;
impure function decryptFromWire "Unpack a wire array received from another FMU and decrypt it"
  input Context ctx;
  input Integer w[:] "Wire array";
  output Real x "m * resolution^k, with the ciphertext's own scale k";
  output Integer verdict "As decrypt";
algorithm
  (x, verdict) := decrypt(ctx, unpack(ctx, w));
  annotation (Documentation(info="<html>
<p>What a key holder does with what the evaluator returns: <a href=\"modelica://EncDyn.Cipher.unpack\">unpack</a>
(a ciphertext of another key, or an array that holds none, stops the simulation) and
<a href=\"modelica://EncDyn.Cipher.decrypt\">decrypt</a>, whose verdict the context counts. Impure: it decrypts.</p>
</html>"));
end decryptFromWire;
