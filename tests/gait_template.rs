//! `mtc gait template` and `regenerate-all --template`: template gaits deterministic, bad input
//! rejected with exit 2 and nothing written, the orbit solver and impact map on their own.
mod common;
use mtc_tools::gait::orbit::{self, OrbitSpec, State};
use mtc_tools::gait::terrain::parse_spec;
use mtc_tools::gait::{GaitLibrary, Terrain};
use std::path::PathBuf;
use std::process::Command;

fn mtc() -> Command {
    Command::new(common::mtc_bin())
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mtc-gait-template-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn template_regeneration_is_byte_identical_and_matches_the_template_command() {
    // The shipped files are optimized gaits now; the template set is made here, twice.
    let (d1, d2) = (tmp("regen1"), tmp("regen2"));
    for d in [&d1, &d2] {
        let out = mtc().args(["gait", "regenerate-all", "--template", "--dir"]).arg(d).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    let mut n = 0;
    for e in std::fs::read_dir(&d1).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap();
        let ours = std::fs::read(&p).unwrap();
        let again = std::fs::read(d2.join(name)).unwrap_or_default();
        assert!(ours == again, "{}: two template regenerations differ", name.to_string_lossy());
        n += 1;
    }
    assert_eq!(n, 8);
    // regenerate-all --template is `mtc gait template` with the shipped arguments.
    let d3 = tmp("regen3");
    for (stem, args) in [("flat", &["--terrain", "flat", "--speed", "0.3,0.5"][..]), ("stairs-hw", &["--terrain", "stairs:0.0635x0.305"][..])] {
        let f = d3.join(format!("{stem}.json"));
        let out = mtc().args(["gait", "template"]).args(args).arg("-o").arg(&f).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        assert!(std::fs::read(&f).unwrap() == std::fs::read(d1.join(format!("{stem}.json"))).unwrap(), "{stem}");
    }
}

fn expect_bad(args: &[&str], needle: &str) {
    let d = tmp(&format!("bad{}", args.len()));
    let f = d.join("x.json");
    let out = mtc().args(["gait", "template"]).args(args).arg("-o").arg(&f).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
    assert_eq!(err.lines().filter(|l| l.starts_with("mtc: error:")).count(), 1, "{err}");
    assert!(!f.exists(), "{args:?} left {}", f.display());
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "temporary files left behind");
}

#[test]
fn bad_specs_exit_2_and_write_nothing() {
    expect_bad(&["--terrain", "lava"], "unknown terrain");
    expect_bad(&["--terrain", "incline:abc"], "not a number");
    expect_bad(&["--terrain", "incline:60"], "30 degrees");
    expect_bad(&["--terrain", "stairs:0.2"], "RISExRUN");
    expect_bad(&["--terrain", "march", "--speed", "0.3"], "in place");
    expect_bad(&["--terrain", "flat", "--speed", "0.5,0.3"], "increasing");
    expect_bad(&["--terrain", "flat", "--step-time", "0"], "--step-time");
    expect_bad(&["--terrain", "flat", "--speed", "3"], "step length");
}

#[test]
fn stairs_speed_sets_the_step_time() {
    let d = tmp("stairs");
    let f = d.join("s.json");
    let out = mtc().args(["gait", "template", "--terrain", "stairs:0.1x0.3", "--speed", "0.5", "-o"]).arg(&f).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lib: GaitLibrary = serde_json::from_slice(&std::fs::read(&f).unwrap()).unwrap();
    assert_eq!(lib.name, "s");
    assert!((lib.gaits[0].step_time - 0.6).abs() < 1e-12);
    assert_eq!(lib.gaits[0].orbit.as_ref().unwrap().impact.p_st_sw, [0.3, 0.1]);
}

#[test]
fn specs_round_trip() {
    for s in ["flat", "march", "incline:8", "incline:-4.5", "stairs:0.2x0.25", "stairs:0.0635x0.305"] {
        let t = parse_spec(s).unwrap();
        assert_eq!(parse_spec(&t.spec()).unwrap(), t, "{s}");
    }
    assert_eq!(parse_spec("stairs:0.2x0.25").unwrap(), Terrain::Stairs { rise: 0.2, run: 0.25 });
}

#[test]
fn impact_map_conserves_angular_momentum_about_the_new_contact() {
    let m = 32.0;
    let st = State { theta_c: 0.12, l: 15.0, r_c: 0.9, rdot_c: 0.3, thetadot_c: 15.0 / (32.0 * 0.81) };
    let p = [0.25, 0.1];
    let plus = orbit::impact_map(m, &st, p, -0.2);
    // Definition: L about a point A = m ((z_c - z_A) xdot - (x_c - x_A) zdot).
    let (x, z) = (0.9 * 0.12f64.sin(), 0.9 * 0.12f64.cos());
    let (xd, zd) = (0.3 * 0.12f64.sin() + 0.9 * 0.12f64.cos() * st.thetadot_c, 0.3 * 0.12f64.cos() - 0.9 * 0.12f64.sin() * st.thetadot_c);
    assert!((st.l - m * (z * xd - x * zd)).abs() < 1e-12, "L is the momentum about the old contact");
    let l_a = m * ((z - p[1]) * xd - (x - p[0]) * zd);
    assert!((plus.l - l_a).abs() < 1e-12, "{} vs {l_a}", plus.l);
    assert!((plus.theta_c - (x - p[0]).atan2(z - p[1])).abs() < 1e-12);
    assert!(plus.theta_c < 0.0, "CoM behind the new foot");
    // The arccos form of eq. LAplus agrees in magnitude.
    assert!((plus.theta_c.abs() - ((0.9 * 0.12f64.cos() - p[1]) / plus.r_c).acos()).abs() < 1e-12);
    assert_eq!(plus.rdot_c, -0.2);
}

#[test]
fn orbits_are_periodic_over_a_range_of_speeds_and_step_times() {
    for &(v, t, pz) in &[(-0.3, 0.4, 0.0), (0.1, 0.3, 0.0), (0.8, 0.5, 0.0), (0.4, 0.35, 0.05), (0.5, 0.5, 0.2)] {
        let spec = OrbitSpec { mass: 32.94, g: 9.81, step_time: t, p_st_sw: [v * t, pz], com_height: 0.85, degree: 5 };
        let o = orbit::solve(&spec).unwrap();
        assert!(o.periodicity < 1e-9, "v={v} T={t}: {}", o.periodicity);
        // Independent of the solver's own residual: the end state maps onto the start state.
        let plus = orbit::impact_map(32.94, &o.minus, spec.p_st_sw, 0.0);
        assert!((plus.theta_c - o.theta_c[0]).abs() < 1e-9 && (plus.l - o.l[0]).abs() < 1e-9);
        assert!((plus.r_c - o.r_c[0]).abs() < 1e-9, "geometric r+ equals the profile's r(0)");
        // Forward walking has positive momentum throughout.
        assert!(o.l.iter().all(|l| l.signum() == v.signum()));
    }
}

#[test]
fn optimize_reports_an_infeasible_incline_with_exit_2_and_writes_nothing() {
    let d = tmp("opt60");
    let f = d.join("x.json");
    let out = mtc().args(["gait", "optimize", "--terrain", "incline:60", "-o"]).arg(&f).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.lines().any(|l| l.starts_with("mtc: error: no feasible gait")), "{err}");
    assert!(!f.exists());
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
}
