//! Build script of the core crate `mtc`.
//!
//! - `generated/model/` (the control model's CasADi C, the only C of the core) becomes the
//!   static library `mtc_gen_model` (cc, warnings on, `-O3`) and the bindgen module
//!   `mtc::ffi::model`. `generated/mpc/` (the reference MPC solver) is compiled by
//!   `tools/build.rs` into mtc-tools instead.
//! - Each terrain folder's registry `generated/<terrain>/terrain.rs` (pure Rust data) is included
//!   as `mtc::terrain::generated::<ident>`, and `mtc::terrain::TERRAINS` lists them.
//!
//! Per-terrain firmware: `MTC_TERRAINS=flat,incline-8 cargo build --release` includes only those
//! terrains (the model is always compiled). Unset: every terrain. Reruns only when `generated/`
//! or `MTC_TERRAINS` changes.
use std::env;
use std::fs;
use std::path::{Path, PathBuf};

/// Folders whose C is compiled into the core (whatever `MTC_TERRAINS` says).
const ALWAYS: &[&str] = &["model"];
/// Folders another crate compiles (`mpc/`: the reference solver, in mtc-tools).
const ELSEWHERE: &[&str] = &["mpc"];

fn files_with_ext(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir(dir)
        .map(|rd| rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file() && p.extension().is_some_and(|x| x == ext)).collect())
        .unwrap_or_default();
    v.sort();
    v
}

fn main() {
    let root = PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let out = PathBuf::from(env::var("OUT_DIR").expect("OUT_DIR"));
    let gen = root.join("generated");
    println!("cargo:rerun-if-changed=generated");
    println!("cargo:rerun-if-env-changed=MTC_TERRAINS");

    let selected: Option<Vec<String>> =
        env::var("MTC_TERRAINS").ok().map(|s| s.split(',').map(|x| x.trim().to_string()).filter(|x| !x.is_empty()).collect());

    let mut dirs: Vec<PathBuf> =
        fs::read_dir(&gen).map(|rd| rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_dir()).collect()).unwrap_or_default();
    dirs.sort();

    let mut mods = String::new();
    let mut compiled = Vec::new();
    let mut terrains = String::new();
    let mut all = Vec::new();
    for dir in dirs {
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        if ELSEWHERE.contains(&name.as_str()) {
            continue;
        }
        let ident = name.replace('-', "_");
        let registry = dir.join("terrain.rs");
        if registry.is_file() {
            if let Some(sel) = &selected {
                if !sel.iter().any(|s| s == &name) {
                    continue;
                }
            }
            terrains.push_str(&format!(
                "/// Terrain `{name}` (`generated/{name}/terrain.rs`).\npub mod {ident} {{ include!({:?}); }}\n",
                registry.display().to_string()
            ));
            all.push(format!("&{ident}::TERRAIN"));
        }
        let c_files = files_with_ext(&dir, "c");
        if c_files.is_empty() || !ALWAYS.contains(&name.as_str()) {
            continue;
        }
        cc::Build::new()
            .files(&c_files)
            .include(&dir)
            .opt_level(3)
            .warnings(true)
            .flag_if_supported("-Wno-unused-parameter")
            .flag_if_supported("-Wno-unused-variable")
            .flag_if_supported("-Wno-unused-but-set-variable")
            .compile(&format!("mtc_gen_{ident}"));

        let headers = files_with_ext(&dir, "h");
        let mut wrapper = String::new();
        for h in &headers {
            wrapper.push_str(&format!("#include \"{}\"\n", h.display()));
        }
        let escaped = regex_escape(&dir.to_string_lossy());
        let bindings = bindgen::Builder::default()
            .header_contents("wrapper.h", &wrapper)
            .clang_arg(format!("-I{}", dir.display()))
            .allowlist_file(format!("{escaped}/.*"))
            .layout_tests(false)
            .generate_comments(false)
            .generate()
            .unwrap_or_else(|e| panic!("bindgen failed on generated/{name}: {e}"));
        let file = out.join(format!("gen_{ident}.rs"));
        bindings.write_to_file(&file).expect("write bindings");
        mods.push_str(&format!(
            "#[allow(non_camel_case_types, non_snake_case, non_upper_case_globals, dead_code, clippy::all)]\npub mod {ident} {{ include!(concat!(env!(\"OUT_DIR\"), \"/gen_{ident}.rs\")); }}\n"
        ));
        compiled.push(name);
    }
    let list: Vec<String> = compiled.iter().map(|n| format!("{n:?}")).collect();
    mods.push_str(&format!(
        "/// Folders of `generated/` compiled into this build.\npub const COMPILED: &[&str] = &[{}];\n",
        list.join(", ")
    ));
    fs::write(out.join("generated_mods.rs"), mods).expect("write generated_mods.rs");
    terrains.push_str(&format!(
        "/// Every terrain included in this build, sorted by name.\npub static ALL: &[&crate::terrain::Terrain] = &[{}];\n",
        all.join(", ")
    ));
    fs::write(out.join("terrains.rs"), terrains).expect("write terrains.rs");
}

fn regex_escape(s: &str) -> String {
    let mut o = String::new();
    for c in s.chars() {
        if "\\.+*?()|[]{}^$".contains(c) {
            o.push('\\');
        }
        o.push(c);
    }
    o
}
