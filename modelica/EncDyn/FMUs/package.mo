within EncDyn;
package FMUs "The models of the FMU contract (docs/fmu_contract.md), for FMI 2.0 co-simulation export"
  annotation (Documentation(info="<html>
<p>Each model here is exported by <code>./build_fmus.sh --exporter omc</code> with
<code>buildModelFMU(EncDyn.FMUs.&lt;Name&gt;, version=\"2.0\", fmuType=\"cs\", fileNamePrefix=\"&lt;Name&gt;\")</code>
into <code>build/fmus/&lt;Name&gt;.fmu</code>. Names, variables, causalities, variabilities, types and defaults
are those of the native FMUs (<code>native_fmus/</code>): the FMU contract is one for both exporters, and a
test compares these declarations with the native model descriptions.</p>
<table border=\"1\" cellspacing=\"0\" cellpadding=\"2\">
<tr><th>FMU</th><th>model</th></tr>
<tr><td>DuffingPlain</td><td><a href=\"modelica://EncDyn.Plants.Duffing\">Plants.Duffing</a></td></tr>
<tr><td>DuffingEncrypted</td><td><a href=\"modelica://EncDyn.Plants.DuffingEncrypted\">Plants.DuffingEncrypted</a></td></tr>
<tr><td>TeleopLocalPlant</td><td><a href=\"modelica://EncDyn.Plants.TeleopLocal\">Plants.TeleopLocal</a></td></tr>
<tr><td>TeleopRemotePlant</td><td><a href=\"modelica://EncDyn.Plants.TeleopRemote\">Plants.TeleopRemote</a></td></tr>
<tr><td>TeleopControllerPlain</td><td><a href=\"modelica://EncDyn.Controllers.Teleop\">Controllers.Teleop</a></td></tr>
<tr><td>TeleopControllerEncrypted</td><td><a href=\"modelica://EncDyn.Controllers.TeleopEncrypted\">Controllers.TeleopEncrypted</a></td></tr>
<tr><td>TeleopKeyHolderLocal</td><td><a href=\"modelica://EncDyn.Split.TeleopKeyHolderLocal\">Split.TeleopKeyHolderLocal</a></td></tr>
<tr><td>TeleopKeyHolderRemote</td><td><a href=\"modelica://EncDyn.Split.TeleopKeyHolderRemote\">Split.TeleopKeyHolderRemote</a></td></tr>
<tr><td>TeleopControllerCloud</td><td><a href=\"modelica://EncDyn.Split.TeleopControllerCloud\">Split.TeleopControllerCloud</a></td></tr>
<tr><td>DuffingSensor</td><td><a href=\"modelica://EncDyn.Split.DuffingSensor\">Split.DuffingSensor</a></td></tr>
<tr><td>DuffingCloudUpdate</td><td><a href=\"modelica://EncDyn.Split.DuffingCloudUpdate\">Split.DuffingCloudUpdate</a></td></tr>
</table>
<p>Timing on a co-simulation master: see <a href=\"modelica://EncDyn.UsersGuide.Timing\">UsersGuide.Timing</a>.</p>
</html>"));
end FMUs;
