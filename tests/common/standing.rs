//! The standing robot as the controller tests build it: the terrain and the decoded standing
//! state (shared by tests/controller.rs and tests/controller_mpc.rs).
use mtc::robot::STAND_WIRE;
use mtc::robot_state::{to_model, RobotState};

/// The flat terrain (else the first compiled in).
#[allow(dead_code)]
pub fn terrain() -> &'static mtc::terrain::Terrain {
    mtc::terrain::find("flat").unwrap_or_else(|_| mtc::terrain::TERRAINS.first().copied().expect("no terrain compiled in"))
}

/// The standing pose's joint angle on the wire (the robot's convention): `STAND_WIRE`, with the
/// springs at their static deflection (shin -0.0396, tarsus 1.5050; README of sim/).
#[allow(dead_code)] // not every test uses every helper
pub fn wire_angle(leg: usize, joint: usize) -> f64 {
    match joint {
        4 => -0.0396,
        5 => 1.5050,
        _ => STAND_WIRE[leg][joint],
    }
}

/// The simulator's standing robot as decoded (README of sim/: shin -0.0396, tarsus 1.5050 on
/// the wire, the springs' static deflection under the robot's weight), pelvis pitched 0.0425.
#[allow(dead_code)]
pub fn standing() -> RobotState {
    let mut s = RobotState::default();
    for leg in 0..2 {
        for j in 0..7 {
            s.q[leg][j] = to_model(leg, j, wire_angle(leg, j));
        }
        s.toe_joint_encoder[leg] = s.q[leg][6];
    }
    let p: f64 = 0.0425;
    s.quat = [(p / 2.0).cos(), 0.0, (p / 2.0).sin(), 0.0];
    s.accel = [-9.81 * p.sin(), 0.0, 9.81 * p.cos()];
    s.radio[8] = 1.0;
    s.calibrated = true;
    s
}
