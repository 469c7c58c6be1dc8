//! `--script "0:stand 2:march 4:walk 0.5,0 25:stand"`: mode changes at times (s since start),
//! each optionally followed by a velocity `VX[,VY]` (m/s; also written `4:walk:0.5,0`).
use mtc::controller::{Mode, UserCommand};
use mtc_tools::error::{Error, Result};

/// One entry: from time `t` on, this command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    /// Start time (s since start).
    pub t: f64,
    /// The command from then on.
    pub cmd: UserCommand,
}

/// Parses `VX[,VY]`.
pub fn parse_velocity(s: &str) -> Option<[f64; 2]> {
    let mut it = s.split(',');
    let vx: f64 = it.next()?.trim().parse().ok()?;
    let vy: f64 = match it.next() {
        Some(v) => v.trim().parse().ok()?,
        None => 0.0,
    };
    if it.next().is_some() || !vx.is_finite() || !vy.is_finite() {
        return None;
    }
    Some([vx, vy])
}

/// Parses a script; `default_velocity` for entries without one (the `--speed`).
pub fn parse(script: &str, default_velocity: [f64; 2]) -> Result<Vec<Entry>> {
    let mut out: Vec<Entry> = Vec::new();
    let bad = |tok: &str, why: &str| Error::bad(format!("--script: {tok:?}: {why} (expected e.g. \"0:stand 2:march 4:walk 0.5,0\")"));
    for tok in script.split_whitespace() {
        let parts: Vec<&str> = tok.split(':').collect();
        match parts.as_slice() {
            [v] => {
                let vel = parse_velocity(v).ok_or_else(|| bad(tok, "not a velocity VX[,VY]"))?;
                let last = out.last_mut().ok_or_else(|| bad(tok, "a velocity before any TIME:MODE"))?;
                last.cmd.velocity = vel;
            }
            [t, m, rest @ ..] => {
                let t: f64 =
                    t.parse().ok().filter(|x: &f64| x.is_finite() && *x >= 0.0).ok_or_else(|| bad(tok, "time is not a number >= 0"))?;
                let mode = Mode::from_name(m).ok_or_else(|| bad(tok, "mode is not damping, stand, march or walk"))?;
                let velocity = match rest {
                    [] => default_velocity,
                    [v] => parse_velocity(v).ok_or_else(|| bad(tok, "not a velocity VX[,VY]"))?,
                    _ => return Err(bad(tok, "too many ':'")),
                };
                if out.last().is_some_and(|e| e.t > t) {
                    return Err(bad(tok, "times must not decrease"));
                }
                out.push(Entry { t, cmd: UserCommand { mode, velocity } });
            }
            [] => {}
        }
    }
    Ok(out)
}

/// The command at time `t` (`fallback` before the first entry).
pub fn at(entries: &[Entry], t: f64, fallback: UserCommand) -> UserCommand {
    entries.iter().take_while(|e| e.t <= t).last().map_or(fallback, |e| e.cmd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_brief_example() {
        let e = parse("0:stand 2:march 4:walk 0.5,0 25:stand", [0.0, 0.0]).unwrap();
        assert_eq!(e.len(), 4);
        assert_eq!(e[2].cmd.mode, Mode::Walk);
        assert_eq!(e[2].cmd.velocity, [0.5, 0.0]);
        assert_eq!(at(&e, 3.0, UserCommand::default()).mode, Mode::March);
        assert_eq!(at(&e, 30.0, UserCommand::default()).mode, Mode::Stand);
        assert!(parse("0:fly", [0.0; 2]).is_err());
        assert!(parse("0.5,0", [0.0; 2]).is_err());
        assert!(parse("3:stand 1:walk", [0.0; 2]).is_err());
    }
}
