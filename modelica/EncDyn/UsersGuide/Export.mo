within EncDyn.UsersGuide;
class Export "Building the FMUs with OpenModelica"
  annotation (Documentation(info="<html>
<p><code>./build_fmus.sh --exporter omc</code> (or <code>auto</code> when <code>omc</code> is on PATH) runs
<code>scripts/export_omc.sh</code>, which</p>
<ol>
<li>builds the C code (<code>scripts/build.sh</code>) and copies <code>build/lib/libcipher*.so</code> with the
bundled GMP and libsodium libraries into <code>EncDyn/Resources/Library/linux64</code> and
<code>cipher.h</code> into <code>EncDyn/Resources/Include</code>;</li>
<li>writes an omc script (<code>orchestrator/omc_export.py</code>) that loads this library and calls, per
model of <a href=\"modelica://EncDyn.FMUs\">EncDyn.FMUs</a>,
<code>buildModelFMU(EncDyn.FMUs.&lt;Name&gt;, version=\"2.0\", fmuType=\"cs\", fileNamePrefix=\"&lt;Name&gt;\")</code>
with <code>--fmiFlags=s:cvode</code>;</li>
<li>runs omc, stops with omc's own messages on any error, adds the cipher library, its backends and the
bundled libraries to each FMU's <code>binaries/linux64</code> (the backends are opened at run time, so no
exporter sees them as dependencies, and OpenModelica never bundles a system libgmp), and checks every FMU
with <code>fmpy.validation</code>.</li>
</ol>
<p><b>Solver.</b> OpenModelica's co-simulation FMUs integrate with forward Euler over the whole communication
step unless told otherwise; <code>--fmiFlags=s:cvode</code> selects CVODE, which the continuous plants need.
The discrete models have no continuous state and are unaffected (OpenModelica then uses no ODE solver).
The flag is stored in the FMU's <code>resources/&lt;Name&gt;_flags.json</code>.</p>
<p><b>From OMEdit.</b> Load <code>modelica/EncDyn/package.mo</code> (File &gt; Open Model/Library File),
run <code>bash scripts/export_omc.sh --resources-only</code> once so that the library and header are in
<code>Resources</code>, then simulate the <a href=\"modelica://EncDyn.Examples\">Examples</a> or export a
model with File &gt; Export &gt; FMU (set Tools &gt; Options &gt; FMI: version 2.0, Co-Simulation, and the
translation flag <code>--fmiFlags=s:cvode</code>).</p>
</html>"));
end Export;
