//! `mtc footplace` and `mtc bench footplace` end to end (the real binary).
mod common;
use std::process::Command;

fn mtc(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(common::mtc_bin()).args(args).output().expect("run mtc");
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s.trim()).unwrap_or_else(|e| panic!("not JSON ({e}): {s}"))
}

/// A terrain with a compiled table (flat in a full build).
fn terrain() -> String {
    let t = mtc_tools::foot_placement::registry::available().next().expect("no compiled foot-placement table: run `mtc gen`");
    t.to_string()
}

#[test]
fn lut_and_direct_print_the_same_placement_as_json() {
    let t = terrain();
    let q = ["--terrain", &t, "--y", "-0.12", "--ydot", "0.25", "--time-left", "0.23", "--vy", "-0.1", "--stance", "left", "--json"];
    let (c1, o1, e1) = mtc(&[&["footplace"], &q[..], &["--method", "lut"]].concat());
    let (c2, o2, e2) = mtc(&[&["footplace"], &q[..], &["--method", "direct"]].concat());
    assert_eq!((c1, c2), (0, 0), "{e1} {e2}");
    let (a, b) = (json(&o1), json(&o2));
    for k in ["y_des", "L_pred", "clamped"] {
        assert!(a.get(k).is_some() && b.get(k).is_some(), "missing key {k}: {o1} {o2}");
    }
    let (ya, yb) = (a["y_des"].as_f64().unwrap(), b["y_des"].as_f64().unwrap());
    assert!((ya - yb).abs() < 2e-3, "lut {ya} vs direct {yb}");
    assert!(ya < 0.0, "left stance places the right foot to the right: {ya}");
    assert_eq!(a["clamped"], false);
}

#[test]
fn outside_the_table_is_reported_clamped() {
    let t = terrain();
    let (c, o, e) = mtc(&["footplace", "--terrain", &t, "--y", "3.0", "--ydot", "0", "--time-left", "0.1", "--json"]);
    assert_eq!(c, 0, "{e}");
    assert_eq!(json(&o)["clamped"], true);
}

#[test]
fn ranges_list_the_three_axes() {
    let t = terrain();
    let (c, o, e) = mtc(&["footplace", "--terrain", &t, "--ranges", "--json"]);
    assert_eq!(c, 0, "{e}");
    let v = json(&o);
    let names: Vec<&str> = v["axes"].as_array().unwrap().iter().map(|a| a["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["y", "ydot", "time_left"]);
    for a in v["axes"].as_array().unwrap() {
        assert!(a["min"].as_f64().unwrap() < a["max"].as_f64().unwrap() && a["n"].as_u64().unwrap() >= 2);
    }
    assert!(v["bytes"].as_u64().unwrap() > 0);
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    let t = terrain();
    for args in [
        vec!["footplace", "--terrain", "no-such-terrain", "--y", "0", "--ydot", "0", "--time-left", "0.1", "--json"],
        vec!["footplace", "--terrain", &t, "--y", "nan", "--ydot", "0", "--time-left", "0.1", "--json"],
        vec!["footplace", "--terrain", &t, "--y", "0", "--ydot", "inf", "--time-left", "0.1", "--method", "direct"],
    ] {
        let (c, o, e) = mtc(&args);
        assert_eq!(c, 2, "{args:?}: {e}");
        assert!(o.is_empty(), "{args:?}: printed {o}");
        assert_eq!(e.trim().lines().count(), 1, "{args:?}: {e}");
        assert!(e.starts_with("mtc: error: "), "{e}");
    }
    // the message names the offending flag
    for (flag, args) in [
        ("--y", ["--y", "nan", "--ydot", "0", "--time-left", "0.1"]),
        ("--ydot", ["--y", "0", "--ydot", "inf", "--time-left", "0.1"]),
        ("--time-left", ["--y", "0", "--ydot", "0", "--time-left", "nan"]),
    ] {
        let mut a = vec!["footplace", "--terrain", &t, "--json"];
        a.extend(args);
        let (c, _o, e) = mtc(&a);
        assert_eq!(c, 2, "{a:?}: {e}");
        assert!(e.starts_with(&format!("mtc: error: {flag}: not a finite number")), "{a:?}: {e}");
    }
    let (c, _o, e) = mtc(&["footplace", "--terrain", &t, "--vy", "nan", "--y", "0", "--ydot", "0", "--time-left", "0.1"]);
    assert!(c == 2 && e.starts_with("mtc: error: --vy: "), "{e}");
}

#[test]
fn plot_into_a_missing_folder_is_bad_input_and_writes_nothing() {
    let t = terrain();
    let dir = std::env::temp_dir().join(format!("mtc-fp-noplot-{}", std::process::id()));
    let out = dir.join("fp.png");
    let (c, o, e) = mtc(&["footplace", "--terrain", &t, "--plot", out.to_str().unwrap()]);
    assert_eq!(c, 2, "{e}");
    assert!(o.is_empty() && e.trim().lines().count() == 1 && e.starts_with("mtc: error: --plot "), "{e}");
    assert!(!dir.exists());
}

#[test]
fn bench_last_line_is_lut_ns() {
    let t = terrain();
    let (c, o, e) = mtc(&["bench", "footplace", "--terrain", &t, "--per-batch", "50", "--batches", "3"]);
    assert_eq!(c, 0, "{e}");
    let last = o.trim().lines().last().unwrap();
    let v: f64 = last.strip_prefix("lut_ns: ").expect(last).parse().unwrap();
    assert!(v > 0.0);
    assert!(o.contains("direct_ns: "));
}

#[test]
fn plot_writes_a_png() {
    let t = terrain();
    let dir = std::env::temp_dir().join(format!("mtc-fp-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("fp.png");
    let (c, _o, e) = mtc(&["footplace", "--terrain", &t, "--plot", out.to_str().unwrap()]);
    assert_eq!(c, 0, "{e}");
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..4], b"\x89PNG");
    let _ = std::fs::remove_dir_all(&dir);
}
