//! The 20-DoF Cassie control model: safe, allocation-free wrappers over the CasADi-generated C in
//! `generated/model/mtc_model.c` (built by `mtc gen` from the example-robot-data SDF; see
//! `codegen/mtc_codegen/model/cassie.py` for the derivation).
//!
//! Coordinates `q` (20, [`COORDS`]): pelvis position in the world frame W (m, z up), pelvis
//! orientation as roll, pitch, yaw with `R_WB = Rz(yaw) Ry(pitch) Rx(roll)` (rad), then per leg
//! (left 6..13, right 13..20) hip roll, hip yaw, hip pitch, knee, shin (knee spring), tarsus (ankle),
//! toe, in the SDF's joint convention (the MuJoCo model `generated/model/cassie.xml` uses the same
//! angles). `qd` is the time derivative of `q` (Euler-angle rates for the base).
//!
//! Equations of motion: `D(q) qdd + C(q, qd) qd + G(q) = B u + J(q)' lambda`, `u` the ten joint-side
//! motor torques (N m) in protocol order (L hip roll, hip yaw, hip pitch, knee, toe, then R).
//! The closed chains (achilles rod, plantar rod), rods and crank included in the inertia, are solved
//! exactly in the generated code; the heel-spring deflection is a function of knee, shin and tarsus.
//!
//! Usage: free functions over a [`Workspace`] (about 60 kB, allocate it once); every function checks
//! its inputs and outputs for NaN/inf and returns [`ModelError`] instead of panicking. Each function
//! evaluates the legs once; the controller should call [`evaluate`] (everything, one pass) per tick.
use crate::ffi::model as c;
use crate::Fault;
use nalgebra::{SMatrix, SVector, Vector3};
use std::os::raw::{c_int, c_longlong};

/// Number of coordinates.
pub const NQ: usize = 20;
/// Number of motors.
pub const NU: usize = 10;
/// A configuration or velocity (20).
pub type VecQ = SVector<f64, NQ>;
/// A 20x20 matrix (mass matrix).
pub type MatQ = SMatrix<f64, NQ, NQ>;

/// The coordinate names, in order.
pub const COORDS: [&str; NQ] = [
    "base_x",
    "base_y",
    "base_z",
    "base_roll",
    "base_pitch",
    "base_yaw",
    "left_hip_roll",
    "left_hip_yaw",
    "left_hip_pitch",
    "left_knee",
    "left_shin",
    "left_tarsus",
    "left_toe",
    "right_hip_roll",
    "right_hip_yaw",
    "right_hip_pitch",
    "right_knee",
    "right_shin",
    "right_tarsus",
    "right_toe",
];
/// Coordinate index of each motor, protocol order.
pub const MOTOR_COORDS: [usize; NU] = [6, 7, 8, 9, 12, 13, 14, 15, 16, 19];
/// Motor names, protocol order.
pub const MOTORS: [&str; NU] = [
    "left_hip_roll",
    "left_hip_yaw",
    "left_hip_pitch",
    "left_knee",
    "left_toe",
    "right_hip_roll",
    "right_hip_yaw",
    "right_hip_pitch",
    "right_knee",
    "right_toe",
];
/// Gear ratios, protocol order (from `codegen/cassie.yaml`).
pub const GEAR: [f64; NU] = crate::robot::GEAR;
/// Joint-side torque limits (N m), protocol order (from `codegen/cassie.yaml`).
pub const TORQUE_LIMIT: [f64; NU] = crate::robot::TORQUE_LIMIT;

pub use crate::Stance;

/// Why a model function returned no result: [`Fault::ModelInput`] (an input was NaN or
/// infinite) or [`Fault::ModelOutput`] (the generated code failed or produced NaN/inf, e.g. a
/// configuration where a rod cannot close).
pub type ModelError = Fault;

const SZ_ARG: usize = c::MTC_MODEL_SZ_ARG as usize;
const SZ_RES: usize = c::MTC_MODEL_SZ_RES as usize;
const SZ_IW: usize = c::MTC_MODEL_SZ_IW as usize;
const SZ_W: usize = c::MTC_MODEL_SZ_W as usize;

/// Work memory for the generated functions (sized by the generator; allocate once, reuse every tick).
pub struct Workspace {
    iw: [c_longlong; SZ_IW],
    w: [f64; SZ_W],
}

impl Workspace {
    /// A zeroed workspace on the heap (the only allocation of this module).
    pub fn new() -> Box<Self> {
        Box::new(Workspace { iw: [0; SZ_IW], w: [0.0; SZ_W] })
    }
}

type CFn = unsafe extern "C" fn(*mut *const f64, *mut *mut f64, *mut c_longlong, *mut f64, c_int) -> c_int;

fn finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// Calls a generated function. Every slice has exactly the dense size of the matching CasADi
/// input/output (guaranteed by the fixed-size types of the callers, checked by tests/model.rs).
fn call(ws: &mut Workspace, f: CFn, args: &[&[f64]], res: &mut [&mut [f64]]) -> Result<(), ModelError> {
    if !args.iter().all(|a| finite(a)) {
        return Err(Fault::ModelInput);
    }
    if args.len() > SZ_ARG || res.len() > SZ_RES {
        return Err(Fault::ModelInput); // never: the wrappers pass the generated counts
    }
    let mut a: [*const f64; SZ_ARG] = [std::ptr::null(); SZ_ARG];
    let mut r: [*mut f64; SZ_RES] = [std::ptr::null_mut(); SZ_RES];
    for (slot, x) in a.iter_mut().zip(args) {
        *slot = x.as_ptr();
    }
    for (slot, x) in r.iter_mut().zip(res.iter_mut()) {
        *slot = x.as_mut_ptr();
    }
    // SAFETY: pointers to live buffers of the sizes the function expects; work arrays sized by
    // the generator's maxima (MTC_MODEL_SZ_*); the generated code is pure (mem 0 unused).
    let rc = unsafe { f(a.as_mut_ptr(), r.as_mut_ptr(), ws.iw.as_mut_ptr(), ws.w.as_mut_ptr(), 0) };
    if rc != 0 || !res.iter().all(|x| finite(x)) {
        return Err(Fault::ModelOutput);
    }
    Ok(())
}

/// Mass matrix D(q) (20x20, kg, kg m, kg m^2), rotor inertia (gear^2 J_rotor) included.
pub fn mass_matrix(ws: &mut Workspace, q: &VecQ, d: &mut MatQ) -> Result<(), ModelError> {
    call(ws, c::mtc_model_D, &[q.as_slice()], &mut [d.as_mut_slice()])
}

/// Coriolis and centrifugal forces C(q, qd) qd (20, generalized forces).
pub fn coriolis(ws: &mut Workspace, q: &VecQ, qd: &VecQ, out: &mut VecQ) -> Result<(), ModelError> {
    call(ws, c::mtc_model_Cqd, &[q.as_slice(), qd.as_slice()], &mut [out.as_mut_slice()])
}

/// Gravity forces G(q) (20; g = 9.81 m/s^2 along -z of W).
pub fn gravity(ws: &mut Workspace, q: &VecQ, out: &mut VecQ) -> Result<(), ModelError> {
    call(ws, c::mtc_model_G, &[q.as_slice()], &mut [out.as_mut_slice()])
}

/// Actuation matrix B (20x10): motor u_k (protocol order) acts on coordinate `MOTOR_COORDS[k]`.
pub fn actuation() -> SMatrix<f64, NQ, NU> {
    let mut b = SMatrix::<f64, NQ, NU>::zeros();
    for (k, &i) in MOTOR_COORDS.iter().enumerate() {
        if let Some(x) = b.get_mut((i, k)) {
            *x = 1.0;
        }
    }
    b
}

/// Centre of mass p_WCoM (m, W).
pub fn com(ws: &mut Workspace, q: &VecQ) -> Result<Vector3<f64>, ModelError> {
    let mut p = Vector3::zeros();
    call(ws, c::mtc_model_com, &[q.as_slice()], &mut [p.as_mut_slice()])?;
    Ok(p)
}

/// Centre-of-mass velocity v_WCoM (m/s, W).
pub fn com_velocity(ws: &mut Workspace, q: &VecQ, qd: &VecQ) -> Result<Vector3<f64>, ModelError> {
    let mut v = Vector3::zeros();
    call(ws, c::mtc_model_com_vel, &[q.as_slice(), qd.as_slice()], &mut [v.as_mut_slice()])?;
    Ok(v)
}

/// Toe and heel points of both feet in W (m): the ends of the foot line (the axis of the 0.0168 m
/// radius foot capsule; the ground touches 0.0168 m below them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feet {
    /// p_W,toe of the left foot (m).
    pub toe_left: Vector3<f64>,
    /// p_W,heel of the left foot (m).
    pub heel_left: Vector3<f64>,
    /// p_W,toe of the right foot (m).
    pub toe_right: Vector3<f64>,
    /// p_W,heel of the right foot (m).
    pub heel_right: Vector3<f64>,
}

/// The four points from the generated 12-vector `[toe_l, heel_l, toe_r, heel_r]`.
fn feet_of(x: &SVector<f64, 12>) -> Feet {
    let v = |i: usize| {
        Vector3::new(
            x.get(i).copied().unwrap_or(f64::NAN),
            x.get(i + 1).copied().unwrap_or(f64::NAN),
            x.get(i + 2).copied().unwrap_or(f64::NAN),
        )
    };
    Feet { toe_left: v(0), heel_left: v(3), toe_right: v(6), heel_right: v(9) }
}

/// Toe and heel positions of both feet.
pub fn feet(ws: &mut Workspace, q: &VecQ) -> Result<Feet, ModelError> {
    let mut x = SVector::<f64, 12>::zeros();
    call(ws, c::mtc_model_feet, &[q.as_slice()], &mut [x.as_mut_slice()])?;
    Ok(feet_of(&x))
}

/// A constraint or output with its Jacobian and Jdot qd (qdd = 0): `hdd = J qdd + jdqd`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics<const N: usize> {
    /// The value (only for position-level quantities; zero for the velocity-level contact).
    pub h: SVector<f64, N>,
    /// d h / d q (N x 20).
    pub j: SMatrix<f64, N, NQ>,
    /// Jdot qd (N).
    pub jdqd: SVector<f64, N>,
}

impl<const N: usize> Default for Kinematics<N> {
    fn default() -> Self {
        Kinematics { h: SVector::zeros(), j: SMatrix::zeros(), jdqd: SVector::zeros() }
    }
}

/// Stance-foot line contact (5 constraints): rows 0-2 the velocity in W of the foot-line midpoint,
/// rows 3-4 the foot's angular velocity along the two foot-frame axes normal to the line (the foot
/// may roll about the line). `h` is left zero (the constraint is on velocities).
pub fn contact(ws: &mut Workspace, stance: Stance, q: &VecQ, qd: &VecQ, out: &mut Kinematics<5>) -> Result<(), ModelError> {
    let f = match stance {
        Stance::Left => c::mtc_model_contact_left as CFn,
        Stance::Right => c::mtc_model_contact_right as CFn,
    };
    out.h.fill(0.0);
    call(ws, f, &[q.as_slice(), qd.as_slice()], &mut [out.j.as_mut_slice(), out.jdqd.as_mut_slice()])
}

/// The four spring constraints (the paper's): h = [left shin, left heel-spring deflection, right shin,
/// right heel-spring deflection] (rad); holding h = 0 makes both springs of both legs rigid.
pub fn springs(ws: &mut Workspace, q: &VecQ, qd: &VecQ, out: &mut Kinematics<4>) -> Result<(), ModelError> {
    call(
        ws,
        c::mtc_model_springs,
        &[q.as_slice(), qd.as_slice()],
        &mut [out.h.as_mut_slice(), out.j.as_mut_slice(), out.jdqd.as_mut_slice()],
    )
}

/// The paper's nine outputs h0(q) (eq. h) for a stance leg, order `mtc::robot::OUTPUTS`:
/// torso pitch, torso roll (rad, of R_WB), stance hip yaw, swing hip yaw (rad), r_c = |p_CoM - p_st| (m),
/// p_st->sw x, y, z (m, W; foot-line midpoints), swing toe pitch (rad, of the toe-heel line, toe down > 0).
pub fn outputs(ws: &mut Workspace, stance: Stance, q: &VecQ, qd: &VecQ, out: &mut Kinematics<9>) -> Result<(), ModelError> {
    let f = match stance {
        Stance::Left => c::mtc_model_outputs_left as CFn,
        Stance::Right => c::mtc_model_outputs_right as CFn,
    };
    call(ws, f, &[q.as_slice(), qd.as_slice()], &mut [out.h.as_mut_slice(), out.j.as_mut_slice(), out.jdqd.as_mut_slice()])
}

/// Angular momentum about the stance foot-line midpoint (N m s, W axes).
pub fn angular_momentum(ws: &mut Workspace, stance: Stance, q: &VecQ, qd: &VecQ) -> Result<Vector3<f64>, ModelError> {
    let f = match stance {
        Stance::Left => c::mtc_model_momentum_left as CFn,
        Stance::Right => c::mtc_model_momentum_right as CFn,
    };
    let mut l = Vector3::zeros();
    call(ws, f, &[q.as_slice(), qd.as_slice()], &mut [l.as_mut_slice()])?;
    Ok(l)
}

/// Everything the controller needs in one tick, from one evaluation of each leg
/// ([`evaluate`]: about 25 us on the 2-core VM, against about 12 us for [`mass_matrix`] alone).
#[derive(Debug, Clone, PartialEq)]
pub struct Dynamics {
    /// Mass matrix D(q).
    pub d: MatQ,
    /// Bias C(q, qd) qd + G(q).
    pub bias: VecQ,
    /// CoM position p_WCoM (m, W).
    pub com: Vector3<f64>,
    /// CoM velocity v_WCoM (m/s, W).
    pub com_vel: Vector3<f64>,
    /// Toe and heel points.
    pub feet: Feet,
    /// The four spring constraints.
    pub springs: Kinematics<4>,
    /// Line-foot contact of the left and right foot (`h` zero).
    pub contact: [Kinematics<5>; 2],
    /// The nine outputs for left and right stance.
    pub outputs: [Kinematics<9>; 2],
    /// Angular momentum about the left and right foot-line midpoints (W).
    pub momentum: [Vector3<f64>; 2],
}

impl Default for Dynamics {
    fn default() -> Self {
        let z = Vector3::zeros();
        Dynamics {
            d: MatQ::zeros(),
            bias: VecQ::zeros(),
            com: z,
            com_vel: z,
            feet: Feet { toe_left: z, heel_left: z, toe_right: z, heel_right: z },
            springs: Kinematics::default(),
            contact: [Kinematics::default(); 2],
            outputs: [Kinematics::default(); 2],
            momentum: [z; 2],
        }
    }
}

impl Dynamics {
    /// Contact of the stance foot.
    pub fn contact_of(&self, st: Stance) -> &Kinematics<5> {
        let [l, r] = &self.contact;
        match st {
            Stance::Left => l,
            Stance::Right => r,
        }
    }
    /// Outputs for a stance leg.
    pub fn outputs_of(&self, st: Stance) -> &Kinematics<9> {
        let [l, r] = &self.outputs;
        match st {
            Stance::Left => l,
            Stance::Right => r,
        }
    }
}

/// Evaluates every quantity at (q, qd) into `out` (no allocation).
pub fn evaluate(ws: &mut Workspace, q: &VecQ, qd: &VecQ, out: &mut Dynamics) -> Result<(), ModelError> {
    let mut feet = SVector::<f64, 12>::zeros();
    let [cl, cr] = &mut out.contact;
    let [ol, or] = &mut out.outputs;
    let [ml, mr] = &mut out.momentum;
    cl.h.fill(0.0);
    cr.h.fill(0.0);
    // order of mtc_model_all's outputs (cassie.Cassie.all_names)
    call(
        ws,
        c::mtc_model_all,
        &[q.as_slice(), qd.as_slice()],
        &mut [
            out.d.as_mut_slice(),
            out.bias.as_mut_slice(),
            out.com.as_mut_slice(),
            out.com_vel.as_mut_slice(),
            feet.as_mut_slice(),
            out.springs.h.as_mut_slice(),
            out.springs.j.as_mut_slice(),
            out.springs.jdqd.as_mut_slice(),
            cl.j.as_mut_slice(),
            cl.jdqd.as_mut_slice(),
            ol.h.as_mut_slice(),
            ol.j.as_mut_slice(),
            ol.jdqd.as_mut_slice(),
            ml.as_mut_slice(),
            cr.j.as_mut_slice(),
            cr.jdqd.as_mut_slice(),
            or.h.as_mut_slice(),
            or.j.as_mut_slice(),
            or.jdqd.as_mut_slice(),
            mr.as_mut_slice(),
        ],
    )?;
    out.feet = feet_of(&feet);
    Ok(())
}

/// A generated function's name with the (rows, cols, nonzeros) of its inputs and of its outputs.
pub type FnShapes = (&'static str, Vec<(usize, usize, usize)>, Vec<(usize, usize, usize)>);

/// Shapes (rows, cols, nonzeros) of every input and output of every wrapped function, from the generated C
/// (for tests: the wrappers above must pass buffers of exactly these sizes).
pub fn generated_shapes() -> Vec<FnShapes> {
    macro_rules! shapes {
        ($name:literal, $nin:ident, $nout:ident, $spin:ident, $spout:ident) => {{
            // SAFETY: the generated sparsity getters return pointers to static arrays
            // [nrow, ncol, ...] for indices below n_in / n_out.
            unsafe {
                // (rows, cols, nnz). CasADi's compressed column format [nrow, ncol, colind.., row..]
                // has colind[0] = 0; a 1 there marks the compact form of a dense pattern.
                let sp = |p: *const c_longlong| {
                    let (r, k) = (*p as usize, *p.add(1) as usize);
                    if *p.add(2) == 1 {
                        (r, k, r * k)
                    } else {
                        (r, k, *p.add(2 + k) as usize)
                    }
                };
                let ins = (0..c::$nin()).map(|i| sp(c::$spin(i))).collect();
                let outs = (0..c::$nout()).map(|i| sp(c::$spout(i))).collect();
                ($name, ins, outs)
            }
        }};
    }
    vec![
        shapes!("D", mtc_model_D_n_in, mtc_model_D_n_out, mtc_model_D_sparsity_in, mtc_model_D_sparsity_out),
        shapes!("Cqd", mtc_model_Cqd_n_in, mtc_model_Cqd_n_out, mtc_model_Cqd_sparsity_in, mtc_model_Cqd_sparsity_out),
        shapes!("G", mtc_model_G_n_in, mtc_model_G_n_out, mtc_model_G_sparsity_in, mtc_model_G_sparsity_out),
        shapes!("com", mtc_model_com_n_in, mtc_model_com_n_out, mtc_model_com_sparsity_in, mtc_model_com_sparsity_out),
        shapes!("com_vel", mtc_model_com_vel_n_in, mtc_model_com_vel_n_out, mtc_model_com_vel_sparsity_in, mtc_model_com_vel_sparsity_out),
        shapes!("feet", mtc_model_feet_n_in, mtc_model_feet_n_out, mtc_model_feet_sparsity_in, mtc_model_feet_sparsity_out),
        shapes!("springs", mtc_model_springs_n_in, mtc_model_springs_n_out, mtc_model_springs_sparsity_in, mtc_model_springs_sparsity_out),
        shapes!(
            "contact_left",
            mtc_model_contact_left_n_in,
            mtc_model_contact_left_n_out,
            mtc_model_contact_left_sparsity_in,
            mtc_model_contact_left_sparsity_out
        ),
        shapes!(
            "contact_right",
            mtc_model_contact_right_n_in,
            mtc_model_contact_right_n_out,
            mtc_model_contact_right_sparsity_in,
            mtc_model_contact_right_sparsity_out
        ),
        shapes!(
            "outputs_left",
            mtc_model_outputs_left_n_in,
            mtc_model_outputs_left_n_out,
            mtc_model_outputs_left_sparsity_in,
            mtc_model_outputs_left_sparsity_out
        ),
        shapes!(
            "outputs_right",
            mtc_model_outputs_right_n_in,
            mtc_model_outputs_right_n_out,
            mtc_model_outputs_right_sparsity_in,
            mtc_model_outputs_right_sparsity_out
        ),
        shapes!(
            "momentum_left",
            mtc_model_momentum_left_n_in,
            mtc_model_momentum_left_n_out,
            mtc_model_momentum_left_sparsity_in,
            mtc_model_momentum_left_sparsity_out
        ),
        shapes!(
            "momentum_right",
            mtc_model_momentum_right_n_in,
            mtc_model_momentum_right_n_out,
            mtc_model_momentum_right_sparsity_in,
            mtc_model_momentum_right_sparsity_out
        ),
        shapes!("all", mtc_model_all_n_in, mtc_model_all_n_out, mtc_model_all_sparsity_in, mtc_model_all_sparsity_out),
    ]
}

/// Facts of the model compiled in (from `generated/model/mtc_model_info.c`).
#[derive(Debug, Clone, PartialEq)]
pub struct Info {
    /// Coordinate names (= [`COORDS`]).
    pub coord_names: [&'static str; NQ],
    /// Lower joint limits (rad; -inf for the base), from the SDF.
    pub q_lower: [f64; NQ],
    /// Upper joint limits (rad; +inf for the base), from the SDF.
    pub q_upper: [f64; NQ],
    /// Motor names, protocol order.
    pub motor_names: [&'static str; NU],
    /// Coordinate index of each motor.
    pub motor_coord: [usize; NU],
    /// Gear ratio of each motor.
    pub gear_ratio: [f64; NU],
    /// Joint-side torque limit (N m).
    pub torque_limit: [f64; NU],
    /// Rotor inertia (kg m^2, motor side).
    pub rotor_inertia: [f64; NU],
    /// Total mass (kg) of the 23 bodies of the SDF.
    pub total_mass: f64,
    /// Knee (shin) spring stiffness (N m/rad) from the SDF.
    pub knee_spring_stiffness: f64,
    /// Heel spring stiffness (N m/rad) from the SDF.
    pub heel_spring_stiffness: f64,
    /// σ with `h_left(S q) = σ h_right(q)`: the nine outputs (eq. h) under the sagittal mirror,
    /// measured on the model by the generator (the hip yaws keep their sign: the SDF mirrors
    /// their axes).
    pub output_mirror: [f64; 9],
}

fn cstr(p: *const std::os::raw::c_char) -> &'static str {
    // SAFETY: the generated tables hold pointers to static NUL-terminated ASCII literals.
    unsafe { std::ffi::CStr::from_ptr(p) }.to_str().unwrap_or("?")
}

/// The compiled model's facts.
pub fn info() -> Info {
    // SAFETY: reads of immutable C constants defined in the generated mtc_model_info.c.
    unsafe {
        Info {
            coord_names: c::mtc_model_coord_names.map(cstr),
            q_lower: c::mtc_model_q_lower,
            q_upper: c::mtc_model_q_upper,
            motor_names: c::mtc_model_motor_names.map(cstr),
            motor_coord: c::mtc_model_motor_coord.map(|v| v as usize),
            gear_ratio: c::mtc_model_gear_ratio,
            torque_limit: c::mtc_model_torque_limit,
            rotor_inertia: c::mtc_model_rotor_inertia,
            total_mass: c::mtc_model_total_mass,
            knee_spring_stiffness: c::mtc_model_knee_spring_stiffness,
            heel_spring_stiffness: c::mtc_model_heel_spring_stiffness,
            output_mirror: c::mtc_model_output_mirror,
        }
    }
}
