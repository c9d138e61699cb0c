within EncDyn.UsersGuide;
class Timing "Sampling and the timing semantics of the FMU contract"
  annotation (Documentation(info="<html>
<p><b>Choice.</b> Every sampled model (Duffing, teleoperation controller) samples with
<code>sample(Ts/2, Ts)</code>: events at t = (k + 1/2) Ts, never at a communication point t = j Ts of a
master stepping with h = n Ts. Outputs are discrete and held between events.</p>
<p><b>Why.</b> A co-simulation FMU can handle a time event that falls exactly on a communication point at
the end of the step ending there or at the start of the next one (rounding of the accumulated sample times
decides), which would shift outputs by one step. With the half-period offset there is no such event, so
the outputs at t = j Ts are the same whichever way a tool handles events, and whether the master's step is
Ts or a multiple of it (OpenModelica's co-simulation doStep integrates up to every time event inside the
step and handles each one).</p>
<p><b>Mapping onto the contract.</b></p>
<ul>
<li>Duffing: after doStep(t, h) exactly round((t + h)/Ts) updates have happened, so doStep performs
round(h/Ts) updates; the outputs after initialization are x0, v0. The forcing of update k uses
t_k = k Ts from a counter, not the event time.</li>
<li>Controller: it evaluates at initialization (from the inputs set then) and at each event. Inputs are held
over a doStep, so the event at t + Ts/2 uses the inputs set at t and its result shows at t + Ts: inputs
sampled at the start of a doStep, outputs from its end on. With h = n Ts it evaluates n times on the same
held inputs, with the same result (no state).</li>
<li>Plants: continuous; the outputs after doStep(t, h) are at t + h, with a = der(v) of the held input.</li>
</ul>
<p><b>Not enforced by the OpenModelica FMUs.</b> The native FMUs reject a doStep that is not a whole multiple
of Ts (fmi2Error naming Ts and h); a Modelica model cannot see the master's step size, so the OpenModelica
FMUs accept any h and then simply hold their outputs between samples: a master must keep h a whole
multiple of Ts itself.</p>
</html>"));
end Timing;
