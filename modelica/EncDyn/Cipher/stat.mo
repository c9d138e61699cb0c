within EncDyn.Cipher;
impure function stat "Statistic of the context (STAT_* constants), cumulative since construction"
  input Context ctx;
  input Integer which "One of the STAT_* constants";
  output Integer value "Clamped to the Integer range";
external "C" value = encdyn_mo_stat(ctx, which)
  annotation (Include="#include \"encdyn_modelica.h\"", Library={"cipher"},
      IncludeDirectory="modelica://EncDyn/Resources/Include",
      LibraryDirectory="modelica://EncDyn/Resources/Library");
  annotation (Documentation(info="<html>
<p>cipher_stat. Impure because the value changes as the context is used.</p>
<p>Impure: see <a href=\"modelica://EncDyn.Cipher\">EncDyn.Cipher</a> (Purity).</p>
</html>"));
end stat;
