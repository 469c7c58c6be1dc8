# mtc run's controller configuration (docs/controller.md). Every key is `section: {field: value}`;
# the names, meanings and units are those of mtc::controller::Config (runtime/controller/config.rs),
# whose defaults are these numbers (tests/controller_config.rs checks they agree). Per-motor lists are
# per leg: hip roll, hip yaw, hip pitch, knee, toe. `terrains: {NAME: {section: {field: value}}}`
# overrides for one terrain.

damping:
  # Damping mode: joint-side motor damping (N m s/rad), per leg motor.
  kd: [4.0, 4.0, 6.0, 6.0, 0.6]
supervisor:
  # Silence: no packet for this long (s) means damping (robot / `--realtime`).
  silence_s: 0.010
  # Consecutive bad packets (NaN, size, out of range) before damping.
  bad_input_limit: 3.0
  # Fall: pelvis tilt (rad, from vertical) beyond this.
  fall_tilt_rad: 0.7
  # Fall: pelvis height above the stance foot (m) below this.
  fall_height_m: 0.55
  # Torque blend after a mode switch or impact (s).
  blend_s: 0.02
stand:
  # Stand: motor PD stiffness (N m/rad), per leg motor.
  kp: [300.0, 150.0, 300.0, 300.0, 30.0]
  # Stand: motor damping (N m s/rad) on the 2-tick encoder difference.
  kd: [6.0, 4.0, 8.0, 8.0, 1.0]
  # Stand: time to ramp the posture target from the entry pose to the nominal (s).
  ramp_s: 1.0
  # Stand: pelvis height PD (N/m, N s/m), a vertical force on the pelvis through both legs.
  height_pd: [0.0, 0.0]
  # Stand: CoM PD over the feet, `[kp_x, kd_x, kp_y, kd_y]` (N/m, N s/m).
  com_pd: [1200.0, 120.0, 1200.0, 120.0]
  # Stand: desired CoM relative to the feet's midpoint `[x, y]` (m; the keyframe's x is 0.0154).
  com_offset: [0.0154, 0.0]
  # Stand: pelvis roll and pitch PD (N m/rad, N m s/rad), a moment through both legs.
  orientation_pd: [300.0, 20.0]
  # Stand: desired pelvis pitch (rad; the keyframe's is 0.0425).
  pitch: 0.0425
  # Stand: pelvis yaw PD toward the yaw at entry (N m/rad, N m s/rad).
  yaw_pd: [100.0, 10.0]
  # Stand: desired pelvis height above the ground (m; the keyframe's is 0.9846).
  height: 0.9846
  # Stand: toe torque limit as a fraction of the foot's CoP window (|τ| <= c F_z l/2).
  cop_margin: 0.85
  # Stand: gravity compensation fraction (0: none, 1: the model's full static torques).
  gravity: 1.0
estimator:
  # Estimator: vertical spring force (N) above which a foot is in contact.
  contact_on_n: 100.0
  # Estimator: vertical spring force (N) below which it leaves contact.
  contact_off_n: 50.0
  # Estimator: velocity process noise (m/s² per sqrt Hz, accelerometer).
  accel_noise: 0.2
  # Estimator: stance-leg kinematic velocity noise (m/s).
  kin_noise: 0.05
  # Estimator: angular-momentum Kalman filter process / measurement noise (N m s).
  l_noise: [0.5, 2.0]
  # Motor velocity low-pass cut-off after the 2-tick difference (Hz).
  motor_velocity_hz: 150.0
walk:
  # Speed command: acceleration limit of the ramps (m/s²), x and y.
  accel_limit: [0.5, 0.3]
  # Walk/march: motor PD stiffness on the output-space IK targets (N m/rad), per leg motor.
  kp: [800.0, 300.0, 800.0, 500.0, 30.0]
  # Walk/march: motor damping (N m s/rad) toward the IK velocity of the references.
  kd: [15.0, 8.0, 16.0, 16.0, 1.0]
  # Walk/march: scale of each output's gait reference (order mtc::robot::OUTPUTS).
  output_scale: [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.3, 1.0]
  # Walk/march: offset of each output's reference (rad, m): torso pitch and r_c held at the stand's,
  # the swing foot placed 3 cm ahead (p_st_sw_x; the bent-knee march drifts forward without it).
  output_offset: [0.0425, 0.0, 0.0, 0.0, 0.87, 0.03, 0.0, 0.0, 0.0]
  # Walk/march: weight of each output's error in the IK targets (1: full correction; torso roll
  # and r_c softened: full r_c correction after touchdown bounces the robot off the ground).
  output_gain: [1.0, 0.5, 1.0, 1.0, 0.3, 1.0, 1.0, 1.0, 1.0]
  # Walk/march: swing-foot height offset reached at the end of the step (m; < 0 reaches for the ground).
  swing_z_end: -0.025
  # Walk/march: weight shift before the first step `[fraction of the half stance width, s]`.
  shift: [0.5, 1.5]
  # Walk/march: largest IK correction per motor (rad).
  max_correction: 0.4
  # Walk/march: use the lateral foot-placement table for p_st_sw_y (1) or the gait's (0).
  foot_placement: 1.0
  # Walk: touchdown when the swing leg's vertical force exceeds this (N) after mid-step.
  touchdown_n: 150.0
  # Walk: touchdown is looked for from this phase on.
  touchdown_phase: 0.6
  # Walk: phase at which an impact is forced (time-out).
  phase_timeout: 1.2
  # Walk: sagittal foot-placement gain on the CoM speed error (m per m/s; Raibert/ALIP).
  alip_gain: 0.6
  # Walk/march: sagittal placement of p_st_sw_x: 1 the ALIP one-step-ahead law (L at the end of the
  # next step reaches m H v_x), 0 the gait's plus `alip_gain` times the speed error.
  sagittal: 1.0
  # Walk/march: velocity correction per metre of pelvis position error against the reference (the
  # entry position plus the integrated command), x and y (1/s).
  position_gain: [0.5, 0.5]
  # Walk/march: largest velocity correction from the position error (m/s).
  position_max: 0.2
  # Walk/march: stance toe torque `c u_g + k (L_des - L_y)` within the CoP window: the static torque's
  # fraction c and the angular-momentum gain k (N m per N m s), `[c, k]`.
  toe: [0.7, 1.0]
  # Walk/march: stance toe torque from the MPC (1: mtc::mpc in march and walk, the toe law the fallback;
  # 2: in walk only; 0: the toe law).
  mpc: 0.0
  # Walk/march: the MPC's budget of Riccati sweeps per tick (warm start; < 1: no solve, fallback).
  mpc_sweeps: 50.0
  # Walk/march: the MPC's θ_c reference: 1 the measured θ_c shifted by the orbit's step mean, 2 by the
  # orbit's θ_c less the measured at the step's first solve, 0 not shifted.
  mpc_recenter: 1.0
  # Walk/march: the MPC tracks the orbit's L scaled by this (0: the CoM height over the orbit's mean r_c).
  mpc_l_scale: 0.0
  # Walk/march: pelvis yaw hold: the stance hip yaw's reference turns the pelvis back by this fraction of
  # the yaw error (against the yaw at entry), the swing hip yaw's lands the swing foot at the entry yaw
  # by this fraction, `[stance, swing]`.
  yaw_gain: [0.0, 0.5]
  # Walk/march: the stance hip yaw's torque within mu_t * F_z * (foot half length + radius), the yaw moment
  # a line foot carries by friction at coefficient mu_t (F_z the estimated contact force); 0: no bound.
  yaw_friction: 0.3
  # Walk/march: torques of the nine outputs. 0: collocated motor PD on IK targets plus the static gravity
  # torque. 1: the PBC in output space (eq. y_law, mtc::pbc: D̄ ë + (C̄ + K_D) ė + K_P e = 0 under the stance
  # foot and springs, gains pbc_kp/pbc_kd); oscillates at the motor-spring modes and falls in the first
  # step here (docs/controller.md, "PBC"). 2: the PBC's model part (the torque of the constrained dynamics
  # that gives ÿ = ÿ_d) plus the collocated motor PD of 0 (walk.kp, walk.kd) in place of the gravity torque.
  pbc: 0.0
  # Walk/march: strength estimate (1: on, 0: off): the model torques (static and the PBC's) are scaled by
  # what standing needed, `Σ|τ| / Σ|u_g|` over the hip pitch and knee motors, filtered over strength_tau s
  # while standing (from strength_tau s after entry), within strength_range.
  strength: 1.0
  # Walk/march: the strength estimate's filter time constant (s).
  strength_tau: 0.3
  # Walk/march: the strength estimate's range `[lo, hi]`.
  strength_range: [0.8, 1.4]
  # Walk/march (pbc 1): the PBC's K_P per output (order mtc::robot::OUTPUTS; N m/rad for angles, N/m for r_c and
  # p_st_sw), about D̄ ω² with ω 20-25 rad/s at a single-support pose.
  pbc_kp: [250.0, 350.0, 270.0, 90.0, 6000.0, 750.0, 700.0, 1700.0, 11.0]
  # Walk/march (pbc 1): the PBC's K_D per output (N m s/rad, N s/m), about 2 D̄ ω (critical damping).
  pbc_kd: [20.0, 28.0, 27.0, 7.0, 950.0, 60.0, 55.0, 140.0, 0.9]
  # Walk/march: the PBC's largest |e| per output fed to K_P (rad, m).
  pbc_e_max: 0.2
radio:
  # Radio: |channel| below this reads as 0 (no override).
  deadband: 0.05
  # Radio: full stick speed (m/s), x and y.
  velocity_max: [1.0, 0.3]

terrains:
  flat: {}
