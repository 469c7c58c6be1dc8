//! Helpers shared by the integration tests that run the `mtc` command.
use std::path::PathBuf;

/// The `mtc` binary of this build (`target/<profile>/mtc`, built from the mtc-cli member; the
/// root package cannot name it through `CARGO_BIN_EXE_*`).
#[allow(dead_code)] // not every test file runs the command
pub fn mtc_bin() -> PathBuf {
    // this test runs as target/<profile>/deps/<name>-<hash>
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(|d| d.parent()).expect("target/<profile>/deps/");
    let bin = dir.join(if cfg!(windows) { "mtc.exe" } else { "mtc" });
    assert!(bin.is_file(), "{} missing: build the workspace first (`cargo build --release`)", bin.display());
    bin
}
