"""Controllers, one family per module, all behind `app.control.base.Controller`.

- `model`: `RobotModel`, the controller's own Pinocchio model (M, b, g, M*, b*, inverse).
- `output`: `InputMap`, joint torque -> plant input (U_s by seed 000 eq. 4.16).
- `pid`: `PID` (seed 001 §7.5-7.6), `PDGravity`, `PD` (§6.2).
- `computed_torque`: `ComputedTorque` (seed 001 §6.3.1).
- `reference_model`: `ReferenceModelController` (seed 000 §5.1).
- `mrac`: `MRAC`, `SingleAxisModel` (seed 000 §5.3).
- `flexible`: `MotorPD`, `LinkPD`, `FeedbackLinearization` and the pole analysis
  (seed 001 §7.7, §8.3.3).
- `flexible_geometry`: the flexible joint's X_k = ad_f^k g, det [X1..X4], Lie brackets,
  the y-chain check (seed 001 §8.1-8.3), for display.
- `flexible_transmission`: Theta_l/U, Theta_m/U, resonance and antiresonance (§7.7);
  the geared link's reflection and rigid limit (§5.2).
- `analysis`: response metrics, windowed RMS, Ziegler-Nichols experiments (§7.5),
  sine-sweep frequency response (LABS.md S7).
"""
