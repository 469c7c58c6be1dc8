//! Build script of the core crate `mtc`: compiles the checked-in generated C under `generated/`.
//!
//! Every sub-folder of `generated/` that holds `.c` files (except `mpc/`, the reference MPC
//! solver, which `tools/build.rs` compiles into mtc-tools) becomes one static library
//! (`mtc_gen_<ident>`, compiled by `cc` with warnings on and `-O3`) and one bindgen module
//! (`mtc::ffi::<ident>`, from the folder's `.h` files). `<ident>` is the folder name with `-`
//! replaced by `_` (`incline-8` -> `incline_8`), so generated C symbols must carry a per-folder
//! prefix to stay unique in the final binary.
//!
//! Per-terrain firmware: `MTC_TERRAINS=flat,incline-8 cargo build --release` compiles only
//! those terrain folders (plus `model/`, always needed). Unset: every folder.
//! For each compiled folder the build sets `cfg(mtc_gen = "<ident>")`. Folders holding the MPC
//! codegen (`mtc_<ident>_mpc_data.c`) are listed in `$OUT_DIR/mpc_registry.rs`, the terrain
//! registry of `mtc::mpc::registry` (so terrains not compiled in are simply absent).
//! Reruns only when `generated/` or `MTC_TERRAINS` changes.
use std::env;
use std::fs;
use std::path::{Path, PathBuf};

/// Folders compiled whatever `MTC_TERRAINS` says.
const ALWAYS: &[&str] = &["model"];
/// Folders another crate compiles (`mpc/`: the reference solver, in mtc-tools).
const ELSEWHERE: &[&str] = &["mpc"];

fn files_with_ext(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == ext))
                .collect()
        })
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
    println!("cargo::rustc-check-cfg=cfg(mtc_gen, values(any()))");

    let selected: Option<Vec<String>> = env::var("MTC_TERRAINS").ok().map(|s| {
        s.split(',').map(|x| x.trim().to_string()).filter(|x| !x.is_empty()).collect()
    });

    let mut dirs: Vec<PathBuf> = fs::read_dir(&gen)
        .map(|rd| rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_dir()).collect())
        .unwrap_or_default();
    dirs.sort();

    let mut mods = String::new();
    let mut compiled = Vec::new();
    // Terrain MPC registry (runtime/mpc/registry.rs): one entry per compiled folder that holds
    // the MPC codegen's `mtc_<ident>_mpc_data.c`.
    let mut mpc_registry = String::from("&[\n");
    for dir in dirs {
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        if ELSEWHERE.contains(&name.as_str()) {
            continue;
        }
        let always = ALWAYS.contains(&name.as_str());
        if !always {
            if let Some(sel) = &selected {
                if !sel.iter().any(|s| s == &name) {
                    continue;
                }
            }
        }
        let c_files = files_with_ext(&dir, "c");
        if c_files.is_empty() {
            continue;
        }
        let ident = name.replace('-', "_");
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
        println!("cargo:rustc-cfg=mtc_gen=\"{ident}\"");
        if dir.join(format!("mtc_{ident}_mpc_data.c")).is_file() {
            let f = |s: &str| format!("mtc_{ident}_mpc_{s}");
            mpc_registry.push_str(&format!(
                "    mpc_entry!({ident}, {name:?}, {}, {}, {}),\n",
                f("consts"),
                f("data"),
                f("data_work")
            ));
        }
        compiled.push(name);
    }
    let list: Vec<String> = compiled.iter().map(|n| format!("{n:?}")).collect();
    mods.push_str(&format!("/// Folders of `generated/` compiled into this build.\npub const COMPILED: &[&str] = &[{}];\n", list.join(", ")));
    fs::write(out.join("generated_mods.rs"), mods).expect("write generated_mods.rs");
    mpc_registry.push_str("]\n");
    fs::write(out.join("mpc_registry.rs"), mpc_registry).expect("write mpc_registry.rs");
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
