//! House rule: every subcommand of `mtc` has `--help` with an example. Walks the command tree
//! from `mtc --help` (the "Commands:" sections) and checks each leaf's help for `Example`.
//! (Being an integration test of mtc-cli, it also makes `cargo test` build `target/<profile>/mtc`,
//! which the root package's tests run.)
use std::process::Command;

fn help(path: &[String]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_mtc")).args(path).arg("--help").output().expect("run mtc");
    assert!(out.status.success(), "mtc {} --help failed: {}", path.join(" "), String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Subcommand names listed under "Commands:" (clap's layout: two spaces, name, spaces, about).
fn subcommands(text: &str) -> Vec<String> {
    let mut in_cmds = false;
    let mut v = Vec::new();
    for line in text.lines() {
        if line.trim_end() == "Commands:" {
            in_cmds = true;
            continue;
        }
        if in_cmds {
            if !line.starts_with("  ") {
                break;
            }
            if let Some(name) = line.split_whitespace().next() {
                if name != "help" && !line.starts_with("    ") {
                    v.push(name.to_string());
                }
            }
        }
    }
    v
}

#[test]
fn every_subcommand_has_help_with_an_example() {
    let mut todo: Vec<Vec<String>> = subcommands(&help(&[])).into_iter().map(|c| vec![c]).collect();
    assert!(todo.len() >= 7, "too few top-level commands found: {todo:?}");
    let mut leaves = 0;
    while let Some(path) = todo.pop() {
        let text = help(&path);
        let subs = subcommands(&text);
        if subs.is_empty() {
            leaves += 1;
            assert!(text.contains("Example"), "`mtc {} --help` shows no example:\n{text}", path.join(" "));
            assert!(text.contains(&format!("mtc {}", path.join(" "))), "`mtc {} --help`: the example does not run this command:\n{text}", path.join(" "));
        }
        for s in subs {
            let mut p = path.clone();
            p.push(s);
            todo.push(p);
        }
    }
    assert!(leaves >= 15, "only {leaves} leaf commands found");
}
