//! The `mtc-gait/1` data model. Field docs give units and shapes; `docs/gait-format.md` is the
//! user-facing description of the same.
use serde::{Deserialize, Serialize};

/// The format tag every file carries in `"format"`.
pub const FORMAT: &str = "mtc-gait/1";

/// The paper's nine virtual-constraint outputs (eq. h), in order, for gaits designed by mtc.
/// Imported gaits keep their source's own output names.
pub const PAPER_OUTPUTS: [&str; 9] = [
    "torso_pitch",
    "torso_roll",
    "stance_hip_yaw",
    "swing_hip_yaw",
    "r_c",
    "p_st_sw_x",
    "p_st_sw_y",
    "p_st_sw_z",
    "swing_toe_pitch",
];

/// A gait library file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaitLibrary {
    /// Always [`FORMAT`].
    pub format: String,
    /// Short name, e.g. `flat`, `incline-8`.
    pub name: String,
    /// What ground the gaits are for.
    pub terrain: Terrain,
    /// Velocity grid; `gaits` is row-major over it (last axis fastest).
    pub grid: Grid,
    /// One gait per grid point (one gait when the grid has no axes).
    pub gaits: Vec<Gait>,
    /// Where the data came from.
    pub provenance: Provenance,
}

/// Terrain kind and parameters; spec strings `flat`, `march`, `incline:DEG`, `stairs:RISExRUN`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Terrain {
    /// Level ground.
    Flat,
    /// Stepping in place on level ground.
    March,
    /// Uniform slope of `deg` degrees (positive uphill in walking direction).
    Incline { deg: f64 },
    /// Stairs, `rise` x `run` in metres.
    Stairs { rise: f64, run: f64 },
    /// Not stated by the source file.
    Unknown,
}

/// Velocity grid axes (0, 1 or 2 of them), each strictly increasing.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Grid {
    /// Axes in order, e.g. `vx` then `vy`.
    pub axes: Vec<Axis>,
}

/// One grid axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// `vx` or `vy` (m/s, pelvis heading frame).
    pub name: String,
    /// Grid values, strictly increasing.
    pub values: Vec<f64>,
}

/// One periodic gait: a right-stance and a left-stance domain, one step each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gait {
    /// Commanded velocity of this grid point, one entry per grid axis (m/s).
    pub velocity: Vec<f64>,
    /// Step time T (s).
    pub step_time: f64,
    /// How phase is computed from time.
    pub phase: Phase,
    /// Bezier degree M; every domain's coefficient rows have M + 1 entries.
    pub bezier_degree: usize,
    /// Lateral step width W (m) when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_width: Option<f64>,
    /// Right-stance domain.
    pub right: Domain,
    /// Left-stance domain.
    pub left: Domain,
    /// Reduced-order nominal orbit of the right-stance step (left is its mirror).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orbit: Option<NominalOrbit>,
}

/// Phase definition: `s = (t - t0) / (tf - t0)`, time-based, `s ∈ [0, 1]` over the step.
/// FROST's `p = [tf, t0]` and flipped `[t0, tf]` exports both import to this.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Phase {
    /// Always `time` for now.
    pub variable: String,
    /// Time at s = 0 (s).
    pub t0: f64,
    /// Time at s = 1 (s).
    pub tf: f64,
}

/// Which leg is on the ground: the core's one [`mtc::Stance`], `"right"` / `"left"` in files.
pub use mtc::Stance;

/// serde view of [`Stance`] (the core carries no serde).
#[derive(Serialize, Deserialize)]
#[serde(remote = "Stance", rename_all = "snake_case")]
enum StanceDef {
    Left,
    Right,
}

/// serde view of `Option<Stance>`.
mod opt_stance {
    use super::{Stance, StanceDef};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct W(#[serde(with = "StanceDef")] Stance);

    pub fn serialize<S: Serializer>(v: &Option<Stance>, s: S) -> Result<S::Ok, S::Error> {
        v.map(W).serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Stance>, D::Error> {
        Ok(Option::<W>::deserialize(d)?.map(|w| w.0))
    }
}

/// One stance domain: named outputs and their Bezier coefficients.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Domain {
    /// Stance leg of this domain.
    #[serde(with = "StanceDef")]
    pub stance: Stance,
    /// Output names, in the source's order (one per coefficient row).
    pub outputs: Vec<String>,
    /// Coefficient matrix, `outputs.len()` rows of `bezier_degree + 1` (rad, m).
    pub coefficients: Vec<Vec<f64>>,
    /// This domain's own time range, when it differs from the gait's `phase` (Caltech's left
    /// stance runs over [0.4, 0.8] s after a right stance over [0, 0.4] s). Same duration;
    /// the domain's phase is `s = (t - t0) / (tf - t0)` with these t0, tf.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<Phase>,
    /// `Some("right")` when this domain was made by relabeling the other one.
    #[serde(default, skip_serializing_if = "Option::is_none", with = "opt_stance")]
    pub relabeled_from: Option<Stance>,
    /// RMS residual per output of the Bezier fit to the samples, when fitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit_residual: Option<Vec<f64>>,
    /// Sampled nominal states, when the source has them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<Samples>,
}

/// Sampled nominal states over one domain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Samples {
    /// Coordinate names of q (and dq), in order.
    #[serde(default)]
    pub coordinates: Vec<String>,
    /// Times (s), strictly increasing.
    pub t: Vec<f64>,
    /// Configurations, one row per time.
    pub q: Vec<Vec<f64>>,
    /// Velocities, one row per time.
    pub dq: Vec<Vec<f64>>,
}

/// Reduced-order (ALIP) nominal orbit of one right-stance step, sagittal plane.
/// `θ_c = atan(x_c / z_c)`, `r_c = sqrt(x_c² + z_c²)` from the stance contact point to the CoM.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NominalOrbit {
    /// Total mass m (kg).
    pub mass: f64,
    /// Gravity g (m/s²).
    pub g: f64,
    /// Sample times over the step (s), from 0 to the step time, strictly increasing.
    pub t: Vec<f64>,
    /// Pendulum length r_c(t) (m).
    pub r_c: Vec<f64>,
    /// CoM angle θ_c(t) (rad).
    pub theta_c: Vec<f64>,
    /// Angular momentum about the stance contact L(t) (N m s).
    #[serde(rename = "L")]
    pub l: Vec<f64>,
    /// Nominal stance ankle torque τ(t) (N m), when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau: Option<Vec<f64>>,
    /// Values just before (`minus`) and after (`plus`) the impact at the end of the step.
    pub impact: OrbitImpact,
}

/// The orbit at the impact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrbitImpact {
    /// Just before impact, about the old stance foot.
    pub minus: OrbitState,
    /// Just after impact, about the new stance foot.
    pub plus: OrbitState,
    /// Stance-to-swing foot vector at impact, sagittal `[x, z]` (m).
    pub p_st_sw: [f64; 2],
}

/// Reduced-order state with rates, at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OrbitState {
    /// θ_c (rad).
    pub theta_c: f64,
    /// L (N m s).
    #[serde(rename = "L")]
    pub l: f64,
    /// r_c (m).
    pub r_c: f64,
    /// ṙ_c (m/s).
    pub rdot_c: f64,
    /// θ̇_c (rad/s).
    pub thetadot_c: f64,
}

/// Where a library came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// Source file name (no directory), or the generator for designed gaits.
    pub source: String,
    /// sha256 of the source file (hex), or of the generator's inputs.
    pub sha256: String,
    /// Importer or generator and its version, e.g. `mtc-import-frost-mat 0.1.0`.
    pub tool: String,
    /// Source format: `frost-mat`, `frost-output-mat`, `caltech-yaml`, `mtc-template`, ...
    pub source_format: String,
}

impl GaitLibrary {
    /// Number of gaits the grid implies.
    pub fn grid_len(&self) -> usize {
        self.grid.axes.iter().map(|a| a.values.len()).product()
    }
}

impl Gait {
    /// The domain for a stance leg.
    pub fn domain(&self, stance: Stance) -> &Domain {
        match stance {
            Stance::Right => &self.right,
            Stance::Left => &self.left,
        }
    }
}
