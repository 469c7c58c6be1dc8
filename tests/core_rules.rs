//! The core crate's rules that are not a lint: its only dependency is nalgebra (plus the
//! generated C it compiles), and its sources (runtime/) use no file system, processes,
//! environment, printing or serde. A check over the text of Cargo.toml and runtime/**.rs.
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn the_core_depends_on_nalgebra_only() {
    let toml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml")).unwrap();
    let deps = toml.split("\n[dependencies]\n").nth(1).expect("[dependencies] of the root package");
    let names: Vec<&str> = deps
        .lines()
        .take_while(|l| !l.starts_with('['))
        .filter_map(|l| l.split(['=', '.']).next().map(str::trim))
        .filter(|n| !n.is_empty() && !n.starts_with('#'))
        .collect();
    assert_eq!(names, ["nalgebra"], "the core's dependencies");
}

#[test]
fn the_core_has_no_files_processes_printing_or_serde() {
    let mut files = Vec::new();
    rust_files(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/runtime")), &mut files);
    assert!(files.len() >= 15, "{files:?}");
    let forbidden = ["std::fs", "std::process", "std::env", "println!", "eprintln!", "print!(", "dbg!(", "serde", "File::"];
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for bad in forbidden {
                assert!(!code.contains(bad), "{}:{}: `{bad}` in the core: {line}", f.display(), i + 1);
            }
        }
    }
}
