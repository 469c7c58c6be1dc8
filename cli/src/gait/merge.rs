//! `mtc gait merge A.json B.json ... -o LIB.json`: one grid library from several libraries
//! ([`mtc_tools::gait::merge`]).
use super::{load, write_library};
use clap::Args;
use mtc_tools::error::{Error, Result};
use mtc_tools::gait::merge::{merge, Input};
use mtc_tools::gait::Terrain;
use std::path::PathBuf;

#[derive(Args)]
pub struct MergeArgs {
    /// mtc-gait/1 libraries (each one or more gaits).
    #[arg(required = true, num_args = 1..)]
    files: Vec<PathBuf>,
    /// Terrain of the merged library (default: the inputs' own, which must agree).
    #[arg(long, value_parser = Terrain::parse_spec)]
    terrain: Option<Terrain>,
    /// Library name (default: the output file's stem).
    #[arg(long)]
    name: Option<String>,
    /// Output mtc-gait/1 JSON (written atomically; nothing is written on error).
    #[arg(short, long)]
    out: PathBuf,
}

pub fn run(a: MergeArgs) -> Result<()> {
    let mut inputs = Vec::with_capacity(a.files.len());
    for f in &a.files {
        let lib = load(f)?;
        let bytes = std::fs::read(f).map_err(|e| Error::bad(format!("{}: cannot read: {e}", f.display())))?;
        inputs.push(Input { name: f.display().to_string(), sha256: super::sha256_hex(&bytes), lib });
    }
    let mut lib = merge(&inputs).map_err(|e| {
        // errors that do not start with the file they concern name all of them
        if inputs.iter().any(|i| e.starts_with(&i.name)) {
            Error::bad(e)
        } else {
            Error::bad(format!("{}: {e}", inputs.iter().map(|i| i.name.as_str()).collect::<Vec<_>>().join(", ")))
        }
    })?;
    lib.name = a.name.unwrap_or_else(|| a.out.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default());
    if let Some(t) = a.terrain {
        lib.terrain = t;
    }
    write_library(&lib, &a.out)?;
    let grid = lib.grid.axes.iter().map(|x| format!("{} {}", x.values.len(), x.name)).collect::<Vec<_>>().join(" x ");
    eprintln!("mtc gait merge: {} file(s), {} gait(s) on {grid} -> {}", a.files.len(), lib.gaits.len(), a.out.display());
    Ok(())
}
