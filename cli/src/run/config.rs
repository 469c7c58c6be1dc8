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
