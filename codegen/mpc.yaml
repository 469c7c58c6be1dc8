# Stance-ankle MPC settings (read by codegen/mtc_codegen/mpc.py). `default` applies to every
# terrain; a terrain name's section overrides single keys. Changing this file changes the
# inputs sha256 of generated/<terrain>/mpc_* (run `mtc gen`).
default:
  N: 50                    # intervals over the one-step horizon
  Q: [200.0, 1.0]          # diag weight on x' = x - x_des, [theta_c (1/rad^2), L (1/(N m s)^2)]
  Q_imp: [2000.0, 10.0]    # diag weight on the state just after impact (eq. x_error)
  H: 0.01                  # weight on tau^2 (1/(N m)^2)
  u_min: -45.0             # default torque bounds (N m); runtime parameters, these are defaults
  u_max: 45.0
  t_imp_min: 0.001         # time to impact is clamped to [t_imp_min, T] (s)
