//! The standing robot as the controller tests build it: the terrain and the decoded standing
//! state (shared by tests/controller.rs and tests/controller_mpc.rs).
use mtc::robot::STAND_WIRE;
use mtc::robot_state::{to_model, RobotState};

/// The flat terrain (else the first compiled in).
pub fn terrain() -> &'static mtc::terrain::Terrain {
    mtc::terrain::find("flat").unwrap_or_else(|_| mtc::terrain::TERRAINS.first().copied().expect("no terrain compiled in"))
}

/// The simulator's standing robot as decoded (README of sim/: shin -0.0396, tarsus 1.5050 on
/// the wire, the springs' static deflection under the robot's weight), pelvis pitched 0.0425.
#[allow(clippy::needless_range_loop)]
pub fn standing() -> RobotState {
    let mut s = RobotState::default();
    for leg in 0..2 {
        for j in 0..7 {
            let w = match j {
                4 => -0.0396,
                5 => 1.5050,
                _ => STAND_WIRE[leg][j],
            };
            s.q[leg][j] = to_model(leg, j, w);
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
