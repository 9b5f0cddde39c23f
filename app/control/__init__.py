"""Controllers, one family per module, all behind `app.control.base.Controller`.

- `model`: `RobotModel`, the controller's own Pinocchio model (M, b, g, M*, b*, inverse).
- `output`: `InputMap`, joint torque -> plant input (U_s by seed 000 eq. 4.16).
- `pid`: `PID` (seed 001 §7.5-7.6), `PDGravity`, `PD` (§6.2).
- `computed_torque`: `ComputedTorque` (seed 001 §6.3.1).
- `reference_model`: `ReferenceModelController` (seed 000 §5.1).
- `mrac`: `MRAC`, `SingleAxisModel` (seed 000 §5.3).
- `flexible`: `MotorPD`, `LinkPD`, `FeedbackLinearization` and the pole analysis
  (seed 001 §7.7, §8.3.3).
"""
