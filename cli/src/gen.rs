//! `mtc gen`: regenerates `generated/` from `trajectories/` through the Python codegen, or checks it.
use clap::Args as ClapArgs;
use mtc_tools::error::{Error, Result};
use mtc_tools::project;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Regenerate generated/ from trajectories/ (byte-identical across runs), or check it is current.
#[derive(ClapArgs)]
#[command(after_help = "Examples:\n  mtc gen                      # regenerate everything\n  mtc gen --terrain flat       # only generated/flat/\n  mtc gen --check              # fail, listing stale files, when generated/ is out of date")]
pub struct Args {
    /// Only this terrain (a trajectories/NAME.json stem); repeatable. Default: all, plus the model.
    #[arg(long = "terrain", value_name = "NAME")]
    terrain: Vec<String>,
    /// Regenerate into a temporary folder and fail, listing stale files, if generated/ differs.
    #[arg(long)]
    check: bool,
}

fn walk(base: &Path, rel: &Path, out: &mut BTreeSet<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(base.join(rel)) else { return };
    for e in rd.flatten() {
        let r = rel.join(e.file_name());
        if e.path().is_dir() {
            walk(base, &r, out);
        } else {
            out.insert(r);
        }
    }
}

fn files(base: &Path, scopes: &[PathBuf]) -> BTreeSet<PathBuf> {
    let mut s = BTreeSet::new();
    for sc in scopes {
        walk(base, sc, &mut s);
    }
    s
}

pub fn run(a: Args) -> Result<()> {
    let root = project::root();
    let gen = root.join("generated");
    let tmp = root.join("target").join(format!("mtc-gen-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(|e| Error::failed(format!("{}: {e}", tmp.display())))?;
    let mut cmd = project::python_module("mtc_codegen");
    cmd.arg("gen").arg("--root").arg(&root).arg("--out").arg(&tmp);
    for t in &a.terrain {
        cmd.arg("--terrain").arg(t);
    }
    // Progress lines are passed through as they come; the codegen's `mtc gen: error: ...` line
    // becomes this command's one error line (main prints it as `mtc: error: ...`, exit 2).
    let (status, _, error_line) = project::run_tool(&mut cmd, "mtc gen: error: ", false)
        .map_err(|e| Error::failed(format!("cannot run {}: {e} (run scripts/setup)", project::python().display())))?;
    let result = if !status.success() {
        if status.code() == Some(2) {
            Err(Error::bad(error_line.unwrap_or_else(|| "mtc gen: bad input (see the lines above)".into())))
        } else {
            Err(Error::failed(format!("codegen failed ({status})")))
        }
    } else {
        sync(&tmp, &gen, &a)
    };
    let _ = std::fs::remove_dir_all(&tmp);
    result
}

fn sync(tmp: &Path, gen: &Path, a: &Args) -> Result<()> {
    let scopes: Vec<PathBuf> =
        if a.terrain.is_empty() { vec![PathBuf::new()] } else { a.terrain.iter().map(PathBuf::from).collect() };
    let new = files(tmp, &scopes);
    let old = files(gen, &scopes);
    let read = |p: &Path| std::fs::read(p).ok();
    let stale: Vec<&PathBuf> = new.iter().filter(|f| old.contains(*f) && read(&tmp.join(f)) != read(&gen.join(f))).collect();
    let missing: Vec<&PathBuf> = new.difference(&old).collect();
    let extra: Vec<&PathBuf> = old.difference(&new).collect();
    if a.check {
        if stale.is_empty() && missing.is_empty() && extra.is_empty() {
            println!("generated/ is up to date ({} files)", new.len());
            return Ok(());
        }
        for (what, list) in [("stale", &stale), ("missing", &missing), ("extra", &extra)] {
            for f in list.iter() {
                println!("{what}: generated/{}", f.display());
            }
        }
        let fix = if a.terrain.is_empty() {
            "mtc gen".to_string()
        } else {
            format!("mtc gen {}", a.terrain.iter().map(|t| format!("--terrain {t}")).collect::<Vec<_>>().join(" "))
        };
        return Err(Error::failed(format!("generated/ is stale: run `{fix}` and commit the result")));
    }
    let io = |e: std::io::Error, p: &Path| Error::failed(format!("{}: {e}", p.display()));
    for f in &extra {
        let p = gen.join(f);
        std::fs::remove_file(&p).map_err(|e| io(e, &p))?;
    }
    for f in stale.iter().chain(missing.iter()) {
        let p = gen.join(f);
        if let Some(d) = p.parent() {
            std::fs::create_dir_all(d).map_err(|e| io(e, d))?;
        }
        let bytes = std::fs::read(tmp.join(f)).map_err(|e| io(e, &tmp.join(f)))?;
        project::write_atomic(&p, &bytes)?;
    }
    println!(
        "generated/: {} written, {} removed, {} unchanged",
        stale.len() + missing.len(),
        extra.len(),
        new.len() - stale.len() - missing.len()
    );
    Ok(())
}
