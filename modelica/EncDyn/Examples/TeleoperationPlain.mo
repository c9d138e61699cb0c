within EncDyn.Examples;
model TeleoperationPlain "Closed-loop teleoperation with the plaintext controller"
  EncDyn.Plants.TeleopLocal local "Local plant with the operator force";
  EncDyn.Plants.TeleopRemote remote "Remote plant in contact with the wall";
  EncDyn.Controllers.Teleop controller "Controller of eqs. (8)-(9)";
equation
  controller.xm = local.x;
  controller.vm = local.v;
  controller.am = local.a;
  controller.xs = remote.x;
  controller.vs = remote.v;
  controller.as = remote.a;
  local.tau = controller.tau_m;
  remote.tau = controller.tau_s;
  annotation (
    experiment(StartTime=0, StopTime=4, Interval=0.004),
    Documentation(info="<html>
<p>Fig. 3 of the seed paper in one model: the operator pushes the local plant (force profile f_m), the
controller couples it to the remote plant, which meets the wall at x_wall. Plot <code>local.x</code> and
<code>remote.x</code>; with the encrypted controller also <code>controller.overflowEvents</code>.</p>
</html>"));
end TeleoperationPlain;
