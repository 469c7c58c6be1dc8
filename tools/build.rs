//! Build script of mtc-tools: compiles `generated/mpc/` (the reference MPC solver, CasADi
//! sqpmethod + qrqp generated C shared by every terrain) into the static library `mtc_gen_mpc`
//! and its bindgen module `mtc_tools::mpc::reference::ffi`. The core crate does not carry it.
use std::env;
use std::fs;
use std::path::{Path, PathBuf};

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

fn main() {
    let here = PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let out = PathBuf::from(env::var("OUT_DIR").expect("OUT_DIR"));
    let root = here.parent().expect("tools/ has a parent").to_path_buf();
    let dir = root.join("generated").join("mpc");
    println!("cargo:rerun-if-changed={}", dir.display());
    let c_files = files_with_ext(&dir, "c");
    if c_files.is_empty() {
        panic!("generated/mpc holds no C: run `mtc gen`");
    }
    cc::Build::new()
        .files(&c_files)
        .include(&dir)
        .opt_level(3)
        .warnings(true)
        .flag_if_supported("-Wno-unused-parameter")
        .flag_if_supported("-Wno-unused-variable")
        .flag_if_supported("-Wno-unused-but-set-variable")
        .compile("mtc_gen_mpc");
    let mut wrapper = String::new();
    for h in files_with_ext(&dir, "h") {
        wrapper.push_str(&format!("#include \"{}\"\n", h.display()));
    }
    let bindings = bindgen::Builder::default()
        .header_contents("wrapper.h", &wrapper)
        .clang_arg(format!("-I{}", dir.display()))
        .allowlist_file(format!("{}/.*", regex_escape(&dir.to_string_lossy())))
        .layout_tests(false)
        .generate_comments(false)
        .generate()
        .unwrap_or_else(|e| panic!("bindgen failed on generated/mpc: {e}"));
    bindings.write_to_file(out.join("gen_mpc.rs")).expect("write bindings");
}
