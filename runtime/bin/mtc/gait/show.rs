//! `mtc gait show`: a library as readable tables (or JSON).
use super::{load, representative};
use mtc::error::{Error, Result};
use mtc::gait::{Domain, Gait, GaitLibrary, Stance};
use std::path::Path;

pub fn show(path: &Path, json: bool, gait: Option<usize>, all: bool) -> Result<()> {
    let lib = load(path)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&lib).map_err(|e| Error::failed(e.to_string()))?);
        return Ok(());
    }
    if let Some(k) = gait {
        if k >= lib.gaits.len() {
            return Err(Error::bad(format!("--gait {k}: {} has gaits 0..{}", path.display(), lib.gaits.len() - 1)));
        }
    }
    summary(path, &lib);
    let picks: Vec<usize> = if all { (0..lib.gaits.len()).collect() } else { vec![gait.unwrap_or_else(|| representative(&lib))] };
    for k in picks {
        println!();
        gait_tables(&lib, k);
    }
    if !all && lib.gaits.len() > 1 {
        println!("\n(showing 1 of {} gaits; --gait INDEX or --all for others)", lib.gaits.len());
    }
    Ok(())
}

fn range(xs: impl Iterator<Item = f64>) -> (f64, f64) {
    xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)))
}

fn fmt_range((a, b): (f64, f64), unit: &str) -> String {
    if (a - b).abs() < 1e-12 { format!("{a:.4} {unit}") } else { format!("{a:.4} .. {b:.4} {unit}") }
}

fn summary(path: &Path, lib: &GaitLibrary) {
    let p = &lib.provenance;
    let g0 = &lib.gaits[0];
    println!("{}: {} ({})", path.display(), lib.name, lib.format);
    println!("  source      {} [{}], sha256 {}, {}", p.source, p.source_format, &p.sha256[..p.sha256.len().min(16)], p.tool);
    println!("  terrain     {}", lib.terrain.spec());
    println!("  step time   {}", fmt_range(range(lib.gaits.iter().map(|g| g.step_time)), "s"));
    println!("  degree      {}", g0.bezier_degree);
    let rel = |d: &Domain| d.relabeled_from.map_or(String::new(), |s| format!(" (relabeled from {})", stance(s)));
    println!("  stances     right{}, left{}", rel(&g0.right), rel(&g0.left));
    println!("  outputs     {}: {}", g0.right.outputs.len(), g0.right.outputs.join(", "));
    if lib.grid.axes.is_empty() {
        println!("  grid        none (one gait)");
    }
    for a in &lib.grid.axes {
        let vals: Vec<String> = a.values.iter().map(|v| format!("{v:.3}")).collect();
        println!("  grid {:<6} {} values (m/s): {}", a.name, a.values.len(), vals.join(" "));
    }
    println!("  gaits       {}", lib.gaits.len());
    let resid: Vec<f64> = lib.gaits.iter().flat_map(|g| [&g.right, &g.left]).flat_map(|d| d.fit_residual.iter().flatten().copied()).collect();
    if resid.is_empty() {
        println!("  fit resid.  none (coefficients taken as given by the source)");
    } else {
        println!("  fit resid.  RMS max {:.3e}, mean {:.3e} over all outputs", range(resid.iter().copied()).1, resid.iter().sum::<f64>() / resid.len() as f64);
    }
    let samples = lib.gaits.iter().filter(|g| g.right.samples.is_some() || g.left.samples.is_some()).count();
    if samples > 0 {
        let s = g0.right.samples.as_ref().or(g0.left.samples.as_ref());
        let (nt, nq) = s.map_or((0, 0), |s| (s.t.len(), s.q.first().map_or(0, |r| r.len())));
        println!("  samples     {samples} gait(s) with sampled states ({nt} times x {nq} coordinates)");
    }
    if lib.gaits.iter().any(|g| g.orbit.is_some()) {
        println!("  orbit       reduced-order nominal orbit present");
    }
}

fn stance(s: Stance) -> &'static str {
    if s == Stance::Right { "right" } else { "left" }
}

fn gait_tables(lib: &GaitLibrary, k: usize) {
    let g: &Gait = &lib.gaits[k];
    let v: Vec<String> = lib.grid.axes.iter().zip(&g.velocity).map(|(a, v)| format!("{}={v:.3}", a.name)).collect();
    println!(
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
        println!("  {} stance{own}{rel}", stance(d.stance));
        let mut head = format!("    {:<28}", "output");
        for j in 0..=g.bezier_degree {
            head += &format!(" {:>10}", format!("a{j}"));
        }
        if d.fit_residual.is_some() {
            head += &format!(" {:>10}", "fit RMS");
        }
        println!("{head}");
        for (i, (name, row)) in d.outputs.iter().zip(&d.coefficients).enumerate() {
            let mut line = format!("    {name:<28}");
            for a in row {
                line += &format!(" {a:>10.5}");
            }
            if let Some(r) = &d.fit_residual {
                line += &format!(" {:>10.2e}", r[i]);
            }
            println!("{line}");
        }
    }
}
