within EncDyn.Cipher;
pure function int32Decode "A decrypted value through the seed code's 32-bit int (parameter decode32)"
  input Real x "The exact decryption, m unit";
  input Real unit "resolution^k of its scale k";
  input Integer decode32 "0: exact; 1: saturating at INT32_MIN/INT32_MAX; 2: wrapping modulo 2^32";
  output Real y "m through an int32, times unit";
protected
  Real m = floor(x/unit + 0.5) "The decrypted integer (exact below 2^53)";
algorithm
  if decode32 == 0 or (m >= -2147483648 and m <= 2147483647) then
    y := x;
  elseif decode32 == 1 then
    y := (if m > 0 then 2147483647 else -2147483648)*unit;
  else
    y := (mod(m + 2147483648, 4294967296) - 2147483648)*unit;
  end if;
  annotation (Documentation(info="<html>
<p>The native FMUs' <code>decode32</code> (docs/fmu_contract.md): the seed code decodes with
<code>static_cast&lt;int&gt;</code> of a Boost <code>cpp_int</code>, which saturates (1); a plain
two's-complement cast wraps (2). An integer that fits an int32 decodes alike in all three. Pure: no
context, no external call.</p>
</html>"));
end int32Decode;
