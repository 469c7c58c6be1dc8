//! The controller's gains and limits ([`Config`]): plain numbers, no serde in the core. The
//! `mtc run` process reads `config/controller.yaml` (sections `damping`, `stand`, ..., and
//! per-terrain overrides) and sets each field by its dotted name through [`Config::set`], so a
//! YAML error names the field. [`Config::default`] holds the reviewed defaults (the same
//! numbers as `config/controller.yaml`, which `tests/controller_config.rs` checks).
//!
//! Per-motor arrays are per leg in motor order hip roll, hip yaw, hip pitch, knee, toe (both
//! legs use the same gains). Units SI: N m/rad, N m s/rad, N, m, s, rad.

/// Declares [`Config`] and its field table in one place.
macro_rules! config {
    ($( $(#[doc = $doc:expr])* $key:literal => $field:ident : $ty:ty = $default:expr ; )*) => {
        /// Gains and limits of every mode (see the module docs; names `section.field`).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Config {
            $( $(#[doc = $doc])* pub $field: $ty, )*
        }
        impl Default for Config {
            fn default() -> Self {
                Config { $( $field: $default, )* }
            }
        }
        impl Config {
            /// Every field's dotted name (`section.field`) and number of values, in order.
            pub const FIELDS: &'static [(&'static str, usize)] = &[ $( ($key, <$ty as Values>::LEN), )* ];

            /// Sets the field `name` (`section.field`) to `values` (one number for a scalar,
            /// the array's length for an array). Errors: the name is unknown, the count is wrong,
            /// or a value is not finite.
            pub fn set(&mut self, name: &str, values: &[f64]) -> Result<(), ConfigError> {
                if !values.iter().all(|v| v.is_finite()) {
                    return Err(ConfigError::NotFinite);
                }
                $( if name == $key {
                    return Values::set_values(&mut self.$field, values);
                } )*
                Err(ConfigError::UnknownField)
            }

            /// The values of the field `name` (for printing the effective configuration).
            pub fn get(&self, name: &str, out: &mut [f64; 16]) -> Option<usize> {
                $( if name == $key {
                    return Some(Values::get_values(&self.$field, out));
                } )*
                None
            }
        }
    };
}

/// Why [`Config::set`] refused a value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigError {
    /// No field of that name.
    UnknownField,
    /// The number of values differs from the field's length.
    WrongLength {
        /// Values the field holds.
        expected: usize,
    },
    /// NaN or infinite.
    NotFinite,
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ConfigError::UnknownField => f.write_str("unknown field"),
            ConfigError::WrongLength { expected: 1 } => f.write_str("expected one number"),
            ConfigError::WrongLength { expected } => write!(f, "expected a list of {expected} numbers"),
            ConfigError::NotFinite => f.write_str("not a finite number"),
        }
    }
}

/// A config field's storage: a number or an array of numbers.
pub trait Values {
    /// Number of values.
    const LEN: usize;
    /// Sets from exactly `LEN` values.
    fn set_values(&mut self, v: &[f64]) -> Result<(), ConfigError>;
    /// Copies the values into `out` (returns the count).
    fn get_values(&self, out: &mut [f64; 16]) -> usize;
}

impl Values for f64 {
    const LEN: usize = 1;
    fn set_values(&mut self, v: &[f64]) -> Result<(), ConfigError> {
        match v {
            [x] => {
                *self = *x;
                Ok(())
            }
            _ => Err(ConfigError::WrongLength { expected: 1 }),
        }
    }
    fn get_values(&self, out: &mut [f64; 16]) -> usize {
        if let Some(o) = out.first_mut() {
            *o = *self;
        }
        1
    }
}

impl<const K: usize> Values for [f64; K] {
    const LEN: usize = K;
    fn set_values(&mut self, v: &[f64]) -> Result<(), ConfigError> {
        if v.len() != K {
            return Err(ConfigError::WrongLength { expected: K });
        }
        self.copy_from_slice(v);
        Ok(())
    }
    fn get_values(&self, out: &mut [f64; 16]) -> usize {
        for (o, x) in out.iter_mut().zip(self) {
            *o = *x;
        }
        K.min(16)
    }
}

config! {
    /// Damping mode: joint-side motor damping (N m s/rad), per leg motor.
    "damping.kd" => damping_kd: [f64; 5] = [4.0, 4.0, 6.0, 6.0, 0.6];
    /// Silence: no packet for this long (s) means damping (robot / `--realtime`).
    "supervisor.silence_s" => silence_s: f64 = 0.010;
    /// Consecutive bad packets (NaN, size, out of range) before damping.
    "supervisor.bad_input_limit" => bad_input_limit: f64 = 3.0;
    /// Fall: pelvis tilt (rad, from vertical) beyond this.
    "supervisor.fall_tilt_rad" => fall_tilt_rad: f64 = 0.7;
    /// Fall: pelvis height above the stance foot (m) below this.
    "supervisor.fall_height_m" => fall_height_m: f64 = 0.55;
    /// Torque blend after a mode switch or impact (s).
    "supervisor.blend_s" => blend_s: f64 = 0.02;
    /// Stand: motor PD stiffness (N m/rad), per leg motor.
    "stand.kp" => stand_kp: [f64; 5] = [300.0, 150.0, 300.0, 300.0, 30.0];
    /// Stand: motor damping (N m s/rad) on the 2-tick encoder difference.
    "stand.kd" => stand_kd: [f64; 5] = [6.0, 4.0, 8.0, 8.0, 1.0];
    /// Stand: time to ramp the posture target from the entry pose to the nominal (s).
    "stand.ramp_s" => stand_ramp_s: f64 = 1.0;
    /// Stand: pelvis height PD (N/m, N s/m), a vertical force on the pelvis through both legs.
    "stand.height_pd" => stand_height_pd: [f64; 2] = [0.0, 0.0];
    /// Stand: CoM PD over the feet, `[kp_x, kd_x, kp_y, kd_y]` (N/m, N s/m).
    "stand.com_pd" => stand_com_pd: [f64; 4] = [1200.0, 120.0, 1200.0, 120.0];
    /// Stand: desired CoM relative to the feet's midpoint `[x, y]` (m; the keyframe's x is 0.0154).
    "stand.com_offset" => stand_com_offset: [f64; 2] = [0.0154, 0.0];
    /// Stand: pelvis roll and pitch PD (N m/rad, N m s/rad), a moment through both legs.
    "stand.orientation_pd" => stand_orientation_pd: [f64; 2] = [300.0, 20.0];
    /// Stand: desired pelvis pitch (rad; the keyframe's is 0.0425).
    "stand.pitch" => stand_pitch: f64 = 0.0425;
    /// Stand: pelvis yaw PD toward the yaw at entry (N m/rad, N m s/rad).
    "stand.yaw_pd" => stand_yaw_pd: [f64; 2] = [100.0, 10.0];
    /// Stand: desired pelvis height above the ground (m; the keyframe's is 0.9846).
    "stand.height" => stand_height: f64 = 0.9846;
    /// Stand: toe torque limit as a fraction of the foot's CoP window (|τ| <= c F_z l/2).
    "stand.cop_margin" => stand_cop_margin: f64 = 0.85;
    /// Stand: gravity compensation fraction (0: none, 1: the model's full static torques).
    "stand.gravity" => stand_gravity: f64 = 1.0;
    /// Estimator: vertical spring force (N) above which a foot is in contact.
    "estimator.contact_on_n" => contact_on_n: f64 = 100.0;
    /// Estimator: vertical spring force (N) below which it leaves contact.
    "estimator.contact_off_n" => contact_off_n: f64 = 50.0;
    /// Estimator: velocity process noise (m/s² per sqrt Hz, accelerometer).
    "estimator.accel_noise" => accel_noise: f64 = 0.2;
    /// Estimator: stance-leg kinematic velocity noise (m/s).
    "estimator.kin_noise" => kin_noise: f64 = 0.05;
    /// Estimator: angular-momentum Kalman filter process / measurement noise (N m s).
    "estimator.l_noise" => l_noise: [f64; 2] = [0.5, 2.0];
    /// Motor velocity low-pass cut-off after the 2-tick difference (Hz).
    "estimator.motor_velocity_hz" => motor_velocity_hz: f64 = 150.0;
    /// Speed command: acceleration limit of the ramps (m/s²), x and y.
    "walk.accel_limit" => walk_accel_limit: [f64; 2] = [0.5, 0.3];
    /// Walk/march: motor PD stiffness on the output-space IK targets (N m/rad), per leg motor.
    "walk.kp" => walk_kp: [f64; 5] = [800.0, 300.0, 800.0, 500.0, 30.0];
    /// Walk/march: motor damping (N m s/rad) toward the IK velocity of the references.
    "walk.kd" => walk_kd: [f64; 5] = [15.0, 8.0, 16.0, 16.0, 1.0];
    /// Walk/march: scale of each output's gait reference (order mtc::robot::OUTPUTS).
    "walk.output_scale" => walk_output_scale: [f64; 9] = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.3, 1.0];
    /// Walk/march: offset of each output's reference (rad, m): torso pitch and r_c held at the stand's.
    "walk.output_offset" => walk_output_offset: [f64; 9] = [0.0425, 0.0, 0.0, 0.0, 0.87, 0.03, 0.0, 0.0, 0.0];
    /// Walk/march: weight of each output's error in the IK targets (1: full correction).
    "walk.output_gain" => walk_output_gain: [f64; 9] = [1.0, 0.5, 1.0, 1.0, 0.3, 1.0, 1.0, 1.0, 1.0];
    /// Walk/march: swing-foot height offset reached at the end of the step (m; < 0 reaches for the ground).
    "walk.swing_z_end" => walk_swing_z_end: f64 = -0.025;
    /// Walk/march: weight shift before the first step `[fraction of the half stance width, s]`.
    "walk.shift" => walk_shift: [f64; 2] = [0.5, 1.5];
    /// Walk/march: largest IK correction per motor (rad).
    "walk.max_correction" => walk_max_correction: f64 = 0.4;
    /// Walk/march: use the lateral foot-placement table for p_st_sw_y (1) or the gait's (0).
    "walk.foot_placement" => walk_foot_placement: f64 = 1.0;
    /// Walk: touchdown when the swing leg's vertical force exceeds this (N) after mid-step.
    "walk.touchdown_n" => walk_touchdown_n: f64 = 150.0;
    /// Walk: touchdown is looked for from this phase on.
    "walk.touchdown_phase" => walk_touchdown_phase: f64 = 0.6;
    /// Walk: phase at which an impact is forced (time-out).
    "walk.phase_timeout" => walk_phase_timeout: f64 = 1.2;
    /// Walk: sagittal foot-placement gain on the CoM speed error (m per m/s; Raibert/ALIP).
    "walk.alip_gain" => walk_alip_gain: f64 = 0.6;
    /// Walk/march: sagittal placement of p_st_sw_x: 1 the ALIP one-step-ahead law (L at the end of
    /// the next step reaches m H v_x), 0 the gait's plus `walk.alip_gain` times the speed error.
    "walk.sagittal" => walk_sagittal: f64 = 1.0;
    /// Walk/march: velocity correction per metre of pelvis position error against the reference
    /// (the entry position plus the integrated command), x and y (1/s).
    "walk.position_gain" => walk_position_gain: [f64; 2] = [0.5, 0.5];
    /// Walk/march: largest velocity correction from the position error (m/s).
    "walk.position_max" => walk_position_max: f64 = 0.2;
    /// Walk/march: stance toe torque `c u_g + k (L_des - L_y)` within the CoP window: the static
    /// torque's fraction `c` and the angular-momentum gain `k` (N m per N m s), `[c, k]`.
    "walk.toe" => walk_toe: [f64; 2] = [0.7, 1.0];
    /// Walk/march: stance toe torque from the MPC (1: `mtc::mpc` in march and walk, the toe law the
    /// fallback; 2: in walk only; 0: the toe law).
    "walk.mpc" => walk_mpc: f64 = 0.0;
    /// Walk/march: the MPC's budget of Riccati sweeps per tick (warm start; < 1: no solve, fallback).
    "walk.mpc_sweeps" => walk_mpc_sweeps: f64 = 50.0;
    /// Walk/march: the MPC's θ_c reference: 1 the measured θ_c shifted by the orbit's step mean, 2 by
    /// the orbit's θ_c less the measured at the step's first solve, 0 not shifted.
    "walk.mpc_recenter" => walk_mpc_recenter: f64 = 1.0;
    /// Walk/march: the MPC tracks the orbit's L scaled by this (0: the CoM height over the orbit's mean r_c).
    "walk.mpc_l_scale" => walk_mpc_l_scale: f64 = 0.0;
    /// Walk/march: pelvis yaw hold: the stance hip yaw's reference turns the pelvis back by this
    /// fraction of the yaw error (against the yaw at entry), the swing hip yaw's lands the swing
    /// foot at the entry yaw by this fraction, `[stance, swing]`.
    "walk.yaw_gain" => walk_yaw_gain: [f64; 2] = [0.0, 0.5];
    /// Walk/march: the stance hip yaw's torque is held within `μ_t F_z ℓ` (`ℓ` the foot's half
    /// length plus its radius, `F_z` the estimated contact force), the yaw moment a line foot carries
    /// by friction at a coefficient `μ_t`; 0: no bound.
    "walk.yaw_friction" => walk_yaw_friction: f64 = 0.3;
    /// Walk/march: torques of the nine outputs. 0: collocated motor PD on IK targets plus the static
    /// gravity torque; 1: the PBC in output space (eq. y_law, `mtc::pbc`: `D̄ ë + (C̄ + K_D) ė + K_P e
    /// = 0` under the stance foot and springs); 2: the PBC's model part (the constrained dynamics'
    /// torque for `ÿ = ÿ_d`) plus the motor PD of 0 in place of the gravity torque.
    "walk.pbc" => walk_pbc: f64 = 0.0;
    /// Walk/march: strength estimate (1: on, 0: off): the model torques (static and the PBC's) are
    /// scaled by what standing needed, `Σ|τ| / Σ|u_g|` over the hip pitch and knee motors, filtered
    /// over `walk.strength_tau` s while standing (from `walk.strength_tau` s after entry), within
    /// `walk.strength_range`.
    "walk.strength" => walk_strength: f64 = 1.0;
    /// Walk/march: the strength estimate's filter time constant (s).
    "walk.strength_tau" => walk_strength_tau: f64 = 0.3;
    /// Walk/march: the strength estimate's range `[lo, hi]`.
    "walk.strength_range" => walk_strength_range: [f64; 2] = [0.8, 1.4];
    /// Walk/march: the PBC's K_P per output (order mtc::robot::OUTPUTS; N m/rad for angles, N/m for
    /// r_c and p_st_sw), about D̄ ω² with ω 20-25 rad/s at a single-support pose.
    "walk.pbc_kp" => walk_pbc_kp: [f64; 9] = [250.0, 350.0, 270.0, 90.0, 6000.0, 750.0, 700.0, 1700.0, 11.0];
    /// Walk/march: the PBC's K_D per output (N m s/rad, N s/m), about 2 D̄ ω (critical damping).
    "walk.pbc_kd" => walk_pbc_kd: [f64; 9] = [20.0, 28.0, 27.0, 7.0, 950.0, 60.0, 55.0, 140.0, 0.9];
    /// Walk/march: the PBC's largest |e| per output fed to K_P (rad, m).
    "walk.pbc_e_max" => walk_pbc_e_max: f64 = 0.2;
    /// Radio: |channel| below this reads as 0 (no override).
    "radio.deadband" => radio_deadband: f64 = 0.05;
    /// Radio: full stick speed (m/s), x and y.
    "radio.velocity_max" => radio_velocity_max: [f64; 2] = [1.0, 0.3];
}
