within EncDyn.Cipher.Evaluator;
impure function stat "Statistic of the public context (EncDyn.Cipher.STAT_* constants), cumulative since construction"
  input PublicContext pub;
  input Integer which "One of the EncDyn.Cipher.STAT_* constants";
  output Integer value "Clamped to the Integer range";
external "C" value = encdyn_mo_stat(pub, which)
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_stat, as <a href=\"modelica://EncDyn.Cipher.stat\">EncDyn.Cipher.stat</a>; <code>STAT_REFUSED</code>
counts the calls the context refused because they need the secret key.</p>
<p>Impure because the value changes as the context is used.</p>
</html>"));
end stat;
