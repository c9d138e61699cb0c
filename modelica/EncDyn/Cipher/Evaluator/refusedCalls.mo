within EncDyn.Cipher.Evaluator;
pure function refusedCalls "Calls the public context refused because they need the secret key (cumulative)"
  input PublicContext pub;
  output Integer refused "STAT_REFUSED, clamped to the Integer range";
external "C" refused = encdyn_mo_refused(pub)
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_stat(<code>STAT_REFUSED</code>): how often something tried to decrypt or (Dyer) encrypt with the
evaluator's context. The split evaluator models output it as <code>refusedCalls</code>, as the native ones do,
for the audit. Pure: no function of this package needs the secret key, so nothing a model built from them
can do changes it.</p>
</html>"));
end refusedCalls;
