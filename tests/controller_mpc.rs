//! The stance-ankle MPC in the controller's loop (`walk.mpc`, runtime/controller/ankle.rs): in
//! single support the MPC runs (report `mpc_status` 1 optimal or 2 budget) and drives the stance
//! toe; a forced failure (budget 0, or NaN θ_c) falls back to the toe law, counted in
//! `events.mpc_fallback`, with the toe law's torques exactly; `walk.mpc` 0 never runs it.
use mtc::controller::ankle::{Ankle, AnkleIn, AnkleOut, T_IMP_FLOOR};
use mtc::controller::{Config, Controller, Mode, Report, UserCommand};
use mtc::impact::ImpactMap;

#[path = "common/standing.rs"]
mod standing;
use standing::{standing, terrain};

/// Reports of 3.5 s asking for `mode` from the start (stand ramp 1 s, weight shift 1.5 s, then
/// single support), a little knee motion so the inputs change.
fn run(cfg: Config, mode: Mode, velocity: [f64; 2]) -> Vec<Report> {
    let mut c = Controller::new(terrain(), cfg).unwrap();
    let cmd = UserCommand { mode, velocity };
    let mut s = standing();
    let knee = s.q[0][3];
    (0..7000)
        .map(|k| {
            s.q[0][3] = knee + 0.01 * (f64::from(k) * 0.01).sin();
            c.tick(Ok(&s), f64::from(k) * 0.0005, &cmd).1
        })
        .collect()
}

/// Single-support ticks: stepping, after the stand ramp and the weight shift.
fn stepping(r: &[Report]) -> Vec<&Report> {
    r.iter().filter(|r| matches!(r.mode, Mode::March | Mode::Walk) && r.t > 2.6).collect()
}

fn with(f: impl FnOnce(&mut Config)) -> Config {
    let mut c = Config::default();
    f(&mut c);
    c
}

#[test]
fn the_mpc_drives_the_stance_toe_in_single_support() {
    for (mode, v) in [(Mode::March, [0.0, 0.0]), (Mode::Walk, [0.5, 0.0])] {
        let on = run(with(|c| c.walk_mpc = 1.0), mode, v);
        let ss = stepping(&on);
        assert!(ss.len() > 1000, "{mode:?}: {} single-support ticks", ss.len());
        for r in &ss {
            assert!(matches!(r.mpc_status, 1 | 2), "{mode:?} t {}: mpc_status {}", r.t, r.mpc_status);
            assert!(r.mpc_tau.is_finite());
        }
        assert!(ss.iter().any(|r| r.mpc_tau != 0.0), "{mode:?}: the MPC's torque is always 0");
        let last = on.last().unwrap();
        assert_eq!(last.events.mpc_fallback, 0, "{mode:?}");
        // before stepping (stand, weight shift) the MPC does not run
        assert!(on.iter().filter(|r| r.t < 1.0).all(|r| r.mpc_status == 0));
        // the toe law's run differs in the stance toe: the MPC's torque was applied
        let off = run(with(|c| c.walk_mpc = 0.0), mode, v);
        assert!(off.iter().all(|r| r.mpc_status == 0 && r.mpc_tau == 0.0));
        let toe = |r: &Report| r.tau[5 * r.stance.index() + 4];
        let differ = on.iter().zip(&off).filter(|(a, b)| a.t > 2.6 && toe(a) != toe(b)).count();
        assert!(differ > 100, "{mode:?}: the stance toe torque differs on {differ} ticks only");
    }
}

#[test]
fn a_budget_of_zero_falls_back_to_the_toe_law_and_counts() {
    let failed = run(with(|c| (c.walk_mpc, c.walk_mpc_sweeps) = (1.0, 0.0)), Mode::March, [0.0; 2]);
    let law = run(with(|c| c.walk_mpc = 0.0), Mode::March, [0.0; 2]);
    let ss = stepping(&failed);
    assert!(ss.len() > 1000);
    assert!(ss.iter().all(|r| r.mpc_status == 3 && r.mpc_tau == 0.0));
    let n = failed.iter().filter(|r| r.mpc_status == 3).count();
    assert_eq!(failed.last().unwrap().events.mpc_fallback as usize, n);
    // the fallback is today's law: the same torques as walk.mpc 0, tick by tick
    for (a, b) in failed.iter().zip(&law) {
        assert_eq!(a.tau, b.tau, "t {}", a.t);
    }
}

/// One solve at 0.5 m/s.
fn solve(a: &mut Ankle, cfg: &Config, theta_c: f64, l: f64, t_imp: f64, lim: f64, map: ImpactMap) -> AnkleOut {
    a.solve(cfg, &AnkleIn { velocity: [0.5, 0.0], theta_c, l, t_imp, lim, h: 0.86 }, map)
}

#[test]
fn the_ankle_mpc_fails_on_a_nan_state_and_recovers() {
    let mut a = Ankle::new(terrain()).unwrap();
    let cfg = Config::default();
    let ok = solve(&mut a, &cfg, -0.05, 15.0, 0.2, 40.0, ImpactMap::Linearized);
    assert!(matches!(ok.status, 1 | 2) && ok.tau.is_some(), "{ok:?}");
    let bad = solve(&mut a, &cfg, f64::NAN, 15.0, 0.2, 40.0, ImpactMap::Linearized);
    assert_eq!((bad.status, bad.tau), (3, None));
    // within the CoP window, and with a time to impact below the floor
    for map in [ImpactMap::Linearized, ImpactMap::LinearizedLiteral, ImpactMap::ReducedOrder] {
        let o = solve(&mut a, &cfg, 0.1, 30.0, 0.0, 3.0, map);
        let u = o.tau.unwrap();
        assert!(matches!(o.status, 1 | 2) && u.abs() <= 3.0 + 1e-9, "{map:?}: {o:?}");
    }
    // a time to impact below the floor solves as the floor
    let (at0, atf) = (
        solve(&mut a, &cfg, 0.1, 30.0, 0.0, 40.0, ImpactMap::Linearized),
        solve(&mut a, &cfg, 0.1, 30.0, T_IMP_FLOOR, 40.0, ImpactMap::Linearized),
    );
    assert_eq!(at0, atf);
    // the reference's shift: the orbit's step mean of θ_c (walk.mpc_recenter 1)
    let rows = &a.mpc().orbit().rows;
    let mean = rows.iter().map(|r| r[1]).sum::<f64>() / rows.len() as f64;
    assert!((a.theta_mean() - mean).abs() < 1e-12);
}
