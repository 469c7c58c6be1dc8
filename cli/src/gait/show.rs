//! `mtc gait show`: a library as readable tables (or JSON).
use super::{load, representative};
use mtc_tools::error::{Error, Result};
use mtc_tools::gait::{Domain, Gait, GaitLibrary, Stance};
use mtc_tools::project::emit;
use std::path::Path;

/// Appends one formatted line to a `String` (the tables are built first, then written at once).
macro_rules! line {
    ($o:expr) => { $o.push('\n') };
    ($o:expr, $($a:tt)*) => {{ $o.push_str(&format!($($a)*)); $o.push('\n'); }};
}

pub fn show(path: &Path, json: bool, gait: Option<usize>, all: bool) -> Result<()> {
    let lib = load(path)?;
    let mut o = String::new();
    if json {
        line!(o, "{}", serde_json::to_string_pretty(&lib).map_err(|e| Error::failed(e.to_string()))?);
        return emit(&o);
    }
    if let Some(k) = gait {
        if k >= lib.gaits.len() {
            return Err(Error::bad(format!("--gait {k}: {} has gaits 0..{}", path.display(), lib.gaits.len() - 1)));
        }
    }
    summary(&mut o, path, &lib);
    let picks: Vec<usize> = if all { (0..lib.gaits.len()).collect() } else { vec![gait.unwrap_or_else(|| representative(&lib))] };
    for k in picks {
        line!(o);
        gait_tables(&mut o, &lib, k);
    }
    if !all && lib.gaits.len() > 1 {
        line!(o, "\n(showing 1 of {} gaits; --gait INDEX or --all for others)", lib.gaits.len());
    }
    emit(&o)
}

/// `x` with `prec` decimals, without the sign of a value that rounds to zero (`-0.0`, `-1e-9`:
/// relabeling negates zero rows, and `-0.00000` reads like a real value).
pub fn fixed(x: f64, prec: usize) -> String {
    let s = format!("{x:.prec$}");
    match s.strip_prefix('-') {
        Some(r) if r.bytes().all(|b| b == b'0' || b == b'.') => r.to_string(),
        _ => s,
    }
}

fn range(xs: impl Iterator<Item = f64>) -> (f64, f64) {
    xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)))
}

fn fmt_range((a, b): (f64, f64), unit: &str) -> String {
    if (a - b).abs() < 1e-12 { format!("{a:.4} {unit}") } else { format!("{a:.4} .. {b:.4} {unit}") }
}

fn summary(o: &mut String, path: &Path, lib: &GaitLibrary) {
    let p = &lib.provenance;
    let g0 = &lib.gaits[0];
    line!(o, "{}: {} ({})", path.display(), lib.name, lib.format);
    line!(o, "  source      {} [{}], sha256 {}, {}", p.source, p.source_format, p.sha256.chars().take(16).collect::<String>(), p.tool);
    line!(o, "  terrain     {}", lib.terrain.spec());
    line!(o, "  step time   {}", fmt_range(range(lib.gaits.iter().map(|g| g.step_time)), "s"));
    line!(o, "  degree      {}", g0.bezier_degree);
    let rel = |d: &Domain| d.relabeled_from.map_or(String::new(), |s| format!(" (relabeled from {})", stance(s)));
    line!(o, "  stances     right{}, left{}", rel(&g0.right), rel(&g0.left));
    line!(o, "  outputs     {}: {}", g0.right.outputs.len(), g0.right.outputs.join(", "));
    if lib.grid.axes.is_empty() {
        line!(o, "  grid        none (one gait)");
    }
    for a in &lib.grid.axes {
        let vals: Vec<String> = a.values.iter().map(|v| format!("{v:.3}")).collect();
        line!(o, "  grid {:<6} {} values (m/s): {}", a.name, a.values.len(), vals.join(" "));
    }
    line!(o, "  gaits       {}", lib.gaits.len());
    let resid: Vec<f64> = lib.gaits.iter().flat_map(|g| [&g.right, &g.left]).flat_map(|d| d.fit_residual.iter().flatten().copied()).collect();
    if resid.is_empty() {
        line!(o, "  fit resid.  none (coefficients taken as given by the source)");
    } else {
        line!(o, "  fit resid.  RMS max {:.3e}, mean {:.3e} over all outputs", range(resid.iter().copied()).1, resid.iter().sum::<f64>() / resid.len() as f64);
    }
    let samples = lib.gaits.iter().filter(|g| g.right.samples.is_some() || g.left.samples.is_some()).count();
    if samples > 0 {
        let s = g0.right.samples.as_ref().or(g0.left.samples.as_ref());
        let (nt, nq) = s.map_or((0, 0), |s| (s.t.len(), s.q.first().map_or(0, |r| r.len())));
        line!(o, "  samples     {samples} gait(s) with sampled states ({nt} times x {nq} coordinates)");
    }
    if lib.gaits.iter().any(|g| g.orbit.is_some()) {
        line!(o, "  orbit       reduced-order nominal orbit present");
    }
}

fn stance(s: Stance) -> &'static str {
    if s == Stance::Right { "right" } else { "left" }
}

fn gait_tables(o: &mut String, lib: &GaitLibrary, k: usize) {
    let g: &Gait = &lib.gaits[k];
    let v: Vec<String> = lib.grid.axes.iter().zip(&g.velocity).map(|(a, v)| format!("{}={v:.3}", a.name)).collect();
    line!(
        o,
        "gait [{k}] {}  step time {:.4} s  phase t0={:.4} tf={:.4} s  degree {}",
        if v.is_empty() { "(no grid)".into() } else { v.join(" ") },
        g.step_time,
        g.phase.t0,
        g.phase.tf,
        g.bezier_degree
    );
    for d in [&g.right, &g.left] {
        let rel = d.relabeled_from.map_or(String::new(), |s| format!(" (relabeled from {})", stance(s)));
        let own = d.phase.as_ref().map_or(String::new(), |p| format!(" (t0={:.4} tf={:.4} s)", p.t0, p.tf));
        line!(o, "  {} stance{own}{rel}", stance(d.stance));
        let mut head = format!("    {:<28}", "output");
        for j in 0..=g.bezier_degree {
            head += &format!(" {:>10}", format!("a{j}"));
        }
        if d.fit_residual.is_some() {
            head += &format!(" {:>10}", "fit RMS");
        }
        line!(o, "{head}");
        for (i, (name, row)) in d.outputs.iter().zip(&d.coefficients).enumerate() {
            let mut line = format!("    {name:<28}");
            for a in row {
                line += &format!(" {:>10}", fixed(*a, 5));
            }
            if let Some(r) = &d.fit_residual {
                line += &format!(" {:>10.2e}", r[i]);
            }
            line!(o, "{line}");
        }
    }
}
