//! `config/controller.yaml` into the core's `mtc::controller::Config`: every key
//! `section: {field: value}` is set by its dotted name (`Config::set`), then the section
//! `terrains: {NAME: {section: {field: value}}}` overrides for the terrain in use. An unknown
//! key, a wrong count or a non-number is one error line naming the file and the key.
use mtc::controller::Config;
use mtc_tools::error::{Error, Result};
use serde_yaml::Value;
use std::path::Path;

fn numbers(v: &Value) -> Option<Vec<f64>> {
    match v {
        Value::Number(n) => n.as_f64().map(|x| vec![x]),
        Value::Sequence(s) => s.iter().map(|x| x.as_f64()).collect(),
        _ => None,
    }
}

fn apply(cfg: &mut Config, file: &Path, prefix: &str, map: &Value) -> Result<()> {
    let Value::Mapping(m) = map else {
        return Err(Error::bad(format!("{}: {prefix}: expected a mapping of sections", file.display())));
    };
    for (sec, fields) in m {
        let sec = sec.as_str().ok_or_else(|| Error::bad(format!("{}: {prefix}: a section name is not a string", file.display())))?;
        if prefix.is_empty() && sec == "terrains" {
            continue;
        }
        let Value::Mapping(fm) = fields else {
            return Err(Error::bad(format!("{}: {prefix}{sec}: expected a mapping of fields", file.display())));
        };
        for (k, v) in fm {
            let k = k.as_str().unwrap_or("?");
            let name = format!("{sec}.{k}");
            let vals = numbers(v)
                .ok_or_else(|| Error::bad(format!("{}: {prefix}{name}: expected a number or a list of numbers", file.display())))?;
            cfg.set(&name, &vals).map_err(|e| Error::bad(format!("{}: {prefix}{name}: {e}", file.display())))?;
        }
    }
    Ok(())
}

/// Loads `file` for `terrain` on top of the core's defaults.
pub fn load(file: &Path, terrain: &str) -> Result<Config> {
    let text = std::fs::read_to_string(file).map_err(|e| Error::bad(format!("{}: {e}", file.display())))?;
    let doc: Value = serde_yaml::from_str(&text).map_err(|e| Error::bad(format!("{}: {e}", file.display())))?;
    let mut cfg = Config::default();
    if doc.is_null() {
        return Ok(cfg);
    }
    apply(&mut cfg, file, "", &doc)?;
    if let Some(t) = doc.get("terrains") {
        let Value::Mapping(tm) = t else {
            return Err(Error::bad(format!("{}: terrains: expected a mapping of terrain names", file.display())));
        };
        if let Some(over) = tm.get(terrain) {
            apply(&mut cfg, file, &format!("terrains.{terrain}."), over)?;
        }
    }
    Ok(cfg)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// config/controller.yaml holds the core's defaults (every field, the same numbers).
    #[test]
    fn the_shipped_file_is_the_defaults() {
        let p = mtc_tools::project::root().join("config/controller.yaml");
        let cfg = load(&p, "flat").unwrap();
        assert_eq!(cfg, Config::default());
        let text = std::fs::read_to_string(&p).unwrap();
        for (name, _) in Config::FIELDS {
            let field = name.split('.').nth(1).unwrap();
            assert!(text.contains(&format!("  {field}:")), "{name} missing from {}", p.display());
        }
    }

    #[test]
    fn a_bad_key_names_file_and_field() {
        let dir = std::env::temp_dir().join(format!("mtc-cfg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("c.yaml");
        std::fs::write(&p, "stand:\n  kp: [1, 2]\n").unwrap();
        let e = load(&p, "flat").unwrap_err().to_string();
        assert!(e.contains("c.yaml") && e.contains("stand.kp") && e.contains("5 numbers"), "{e}");
        std::fs::write(&p, "stand:\n  kq: 1\nterrains:\n  flat:\n    stand:\n      ramp_s: 2\n").unwrap();
        assert!(load(&p, "flat").unwrap_err().to_string().contains("stand.kq"));
        std::fs::write(&p, "terrains:\n  flat:\n    stand:\n      ramp_s: 2\n").unwrap();
        assert_eq!(load(&p, "flat").unwrap().stand_ramp_s, 2.0);
        assert_eq!(load(&p, "incline-8").unwrap().stand_ramp_s, Config::default().stand_ramp_s);
        std::fs::remove_dir_all(&dir).ok();
    }
}
