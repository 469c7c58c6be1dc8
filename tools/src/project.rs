//! Where the project lives: root folder, the Python of `.venv`, atomic file writes.
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The project root: `$MTC_ROOT`, else the workspace this crate was built from (the parent of
/// `tools/`).
pub fn root() -> PathBuf {
    std::env::var_os("MTC_ROOT").map(PathBuf::from).unwrap_or_else(|| {
        let here = Path::new(env!("CARGO_MANIFEST_DIR"));
        here.parent().unwrap_or(here).to_path_buf()
    })
}

/// The Python interpreter for codegen and sim: `$MTC_PYTHON`, else `<root>/.venv/bin/python`.
pub fn python() -> PathBuf {
    std::env::var_os("MTC_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join(".venv/bin/python"))
}

/// A `python -m MODULE` command with `codegen/` and `sim/` on `PYTHONPATH`.
pub fn python_module(module: &str) -> Command {
    let r = root();
    let mut c = Command::new(python());
    c.arg("-m").arg(module);
    c.env("PYTHONPATH", format!("{}:{}", r.join("codegen").display(), r.join("sim").display()));
    c
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, then rename.
/// On error nothing is left at `path`. A folder that does not exist is bad input (exit 2); other
/// write failures (permissions, full disk) are failures (exit 1).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| Error::bad(format!("{}: not a file path", path.display())))?;
    if !dir.is_dir() {
        return Err(Error::bad(format!("{}: folder {} does not exist", path.display(), dir.display())));
    }
    let tmp = dir.join(format!(".{}.tmp{}", name.to_string_lossy(), std::process::id()));
    std::fs::write(&tmp, bytes)
        .and_then(|_| std::fs::rename(&tmp, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            Error::failed(format!("{}: cannot write: {e}", path.display()))
        })
}

/// The shared data folder (`../shared` beside the project, or `$MTC_SHARED`), if present.
pub fn shared() -> Option<PathBuf> {
    let p = std::env::var_os("MTC_SHARED").map(PathBuf::from).unwrap_or_else(|| root().join("../shared"));
    p.is_dir().then_some(p)
}

/// Writes `text` to stdout in one go; a reader that closed the pipe early (`mtc ... | head`) is
/// not an error (`println!` would panic there).
pub fn emit(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::failed(format!("stdout: {e}"))),
        _ => Ok(()),
    }
}

/// Runs a Python tool whose progress goes to stderr and whose bad-input message is one stderr
/// line `<error_prefix>message`: stderr lines are passed through as they come, except the first
/// such line, whose message is returned (for the caller's one `mtc: error:` line). Stdout is
/// captured (`capture_stdout`) or inherited.
pub fn run_tool(cmd: &mut Command, error_prefix: &str, capture_stdout: bool) -> std::io::Result<(std::process::ExitStatus, Vec<u8>, Option<String>)> {
    use std::io::{BufRead, BufReader, Read};
    use std::process::Stdio;
    cmd.stderr(Stdio::piped());
    if capture_stdout {
        cmd.stdout(Stdio::piped());
    }
    let mut child = cmd.spawn()?;
    let reader = child.stdout.take().map(|mut s| {
        std::thread::spawn(move || {
            let mut v = Vec::new();
            let _ = s.read_to_end(&mut v);
            v
        })
    });
    let mut error_line = None;
    if let Some(err) = child.stderr.take() {
        for line in BufReader::new(err).lines().map_while(|l| l.ok()) {
            match line.strip_prefix(error_prefix) {
                Some(msg) if error_line.is_none() => error_line = Some(msg.to_string()),
                _ => eprintln!("{line}"),
            }
        }
    }
    let status = child.wait()?;
    let stdout = reader.and_then(|h| h.join().ok()).unwrap_or_default();
    Ok((status, stdout, error_line))
}
