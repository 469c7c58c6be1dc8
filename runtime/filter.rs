//! Small allocation-free filters of the 2 kHz tick: a first-order low-pass ([`LowPass`]), a
//! first-order high-pass ([`HighPass`]) and the 2-tick encoder difference ([`Diff2`]) the
//! controller uses for motor velocities instead of the drives' 9-tap FIR (2 ms group delay;
//! the difference has 0.5 ms). Non-finite inputs are ignored (the state is held).
use core::f64::consts::PI;

/// `y += a (x - y)`, `a = 1 - exp(-2 pi f dt)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LowPass {
    a: f64,
    y: f64,
    init: bool,
}

impl LowPass {
    /// Cut-off `hz` at sample time `dt` (s). `hz <= 0` or non-finite: pass-through.
    pub fn new(hz: f64, dt: f64) -> LowPass {
        let a = if hz.is_finite() && hz > 0.0 && dt > 0.0 { 1.0 - (-2.0 * PI * hz * dt).exp() } else { 1.0 };
        LowPass { a, y: 0.0, init: false }
    }
    /// One sample; the first sample initializes the state.
    pub fn update(&mut self, x: f64) -> f64 {
        if x.is_finite() {
            if self.init {
                self.y += self.a * (x - self.y);
            } else {
                self.y = x;
                self.init = true;
            }
        }
        self.y
    }
    /// The output.
    pub fn value(&self) -> f64 {
        self.y
    }
    /// Forgets the state (the next sample initializes it).
    pub fn reset(&mut self) {
        self.init = false;
    }
}

/// First-order high-pass `y = x - lowpass(x)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HighPass {
    lp: LowPass,
}

impl HighPass {
    /// Cut-off `hz` at sample time `dt`.
    pub fn new(hz: f64, dt: f64) -> HighPass {
        HighPass { lp: LowPass::new(hz, dt) }
    }
    /// One sample.
    pub fn update(&mut self, x: f64) -> f64 {
        if x.is_finite() {
            x - self.lp.update(x)
        } else {
            0.0
        }
    }
}

/// Velocity from positions two samples apart, `(x_k - x_{k-2}) / (2 dt)`, then a low-pass.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Diff2 {
    x: [f64; 2],
    n: u8,
    dt: f64,
    lp: LowPass,
}

impl Diff2 {
    /// Sample time `dt` (s), low-pass cut-off `hz` (<= 0: none).
    pub fn new(dt: f64, hz: f64) -> Diff2 {
        Diff2 { x: [0.0; 2], n: 0, dt, lp: LowPass::new(hz, dt) }
    }
    /// One position sample; the velocity (0 until two samples were seen).
    pub fn update(&mut self, x: f64) -> f64 {
        if !x.is_finite() {
            return self.lp.value();
        }
        let [x1, x2] = self.x;
        let v = match self.n {
            0 => 0.0,
            1 => (x - x1) / self.dt,
            _ => (x - x2) / (2.0 * self.dt),
        };
        self.x = [x, x1];
        self.n = self.n.saturating_add(1).min(2);
        self.lp.update(v)
    }
    /// The last velocity.
    pub fn value(&self) -> f64 {
        self.lp.value()
    }
}
