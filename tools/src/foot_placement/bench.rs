//! `mtc bench footplace`: median evaluation time of the `direct` and `lut` methods on the same
//! random queries, measured in the same run. Also the deterministic query generator the tests use.
use super::lut::{lut, Lut};
use super::{direct, LateralModel, Query};
use crate::gait::Stance;
use std::hint::black_box;
use std::time::Instant;

/// Small deterministic PRNG (xorshift64*), so benchmarks and tests need no extra crate.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a non-zero seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed.max(1))
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }
}

/// A random query inside the table's operating range (axes and validated v_y), either stance.
/// For left stance the mirrored state is drawn inside the right-stance table.
pub fn random_query(rng: &mut Rng, t: &Lut<'_>) -> Query {
    let ax = &t.axes;
    let (y, yd) = (rng.range(ax[0][0], ax[0][ax[0].len() - 1]), rng.range(ax[1][0], ax[1][ax[1].len() - 1]));
    let tl = rng.range(ax[2][0], ax[2][ax[2].len() - 1]);
    let vy = rng.range(t.params.vy_min, t.params.vy_max);
    if rng.uniform() < 0.5 {
        Query { stance: Stance::Right, y, ydot: yd, time_left: tl, vy }
    } else {
        Query { stance: Stance::Left, y: -y, ydot: -yd, time_left: tl, vy: -vy }
    }
}

/// Medians (ns per evaluation) of both methods.
#[derive(Debug, Clone, Copy)]
pub struct Report {
    /// `direct` median (ns).
    pub direct_ns: f64,
    /// `lut` median (ns).
    pub lut_ns: f64,
    /// Evaluations per batch.
    pub per_batch: usize,
    /// Batches per method.
    pub batches: usize,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Times `batches` batches of `per_batch` evaluations of each method on the same queries.
pub fn run(model: &LateralModel, t: &Lut<'_>, per_batch: usize, batches: usize) -> Report {
    let mut rng = Rng::new(0x5eed);
    let qs: Vec<Query> = (0..per_batch).map(|_| random_query(&mut rng, t)).collect();
    let time = |f: &dyn Fn(&Query) -> f64| -> f64 {
        let mut meds = Vec::with_capacity(batches);
        // one untimed warm-up batch (caches, branch predictors, CPU clock)
        black_box(qs.iter().map(|q| f(black_box(q))).sum::<f64>());
        for _ in 0..batches {
            let t0 = Instant::now();
            let mut acc = 0.0;
            for q in &qs {
                acc += f(black_box(q));
            }
            black_box(acc);
            meds.push(t0.elapsed().as_nanos() as f64 / per_batch as f64);
        }
        median(meds)
    };
    let lut_ns = time(&|q| lut(t, q).map_or(0.0, |p| p.y_des));
    let direct_ns = time(&|q| direct(model, q).map_or(0.0, |p| p.y_des));
    Report { direct_ns, lut_ns, per_batch, batches }
}
