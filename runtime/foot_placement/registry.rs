//! Which terrains' foot-placement tables are compiled into this build. `build.rs` compiles
//! `generated/<terrain>/` (all, or those in `MTC_TERRAINS`) and sets `cfg(mtc_gen = "<ident>")`;
//! a terrain that is not compiled in (or whose generated table is marked unavailable) gives
//! `None`, never a link error.
use super::lut::Lut;

/// Terrains the registry knows (the paper's set and the template gaits).
pub const KNOWN: &[&str] =
    &["march", "flat", "incline-4", "incline-8", "incline-15", "incline-20", "stairs-20x25", "stairs-hw"];

#[allow(unused_macros)]
macro_rules! view {
    ($ident:ident) => {
        paste::paste! {{
            use crate::ffi::$ident as f;
            // SAFETY: the generated accessors return pointers to `static const double` arrays of
            // the length they write to `n` (or NULL with n = 0), valid for the program's lifetime.
            unsafe {
                if f::[<mtc_ $ident _footplace_available>]() != 1 {
                    None
                } else {
                    let slice = |p: *const f64, n: i32| -> &'static [f64] {
                        if p.is_null() || n <= 0 { &[] } else { std::slice::from_raw_parts(p, n as usize) }
                    };
                    let mut n = [0i32; 5];
                    let a0 = slice(f::[<mtc_ $ident _footplace_axis>](0, &mut n[0]), n[0]);
                    let a1 = slice(f::[<mtc_ $ident _footplace_axis>](1, &mut n[1]), n[1]);
                    let a2 = slice(f::[<mtc_ $ident _footplace_axis>](2, &mut n[2]), n[2]);
                    let d = slice(f::[<mtc_ $ident _footplace_data>](&mut n[3]), n[3]);
                    let p = slice(f::[<mtc_ $ident _footplace_params>](&mut n[4]), n[4]);
                    Lut::new([a0, a1, a2], d, p)
                }
            }
        }}
    };
}

/// The compiled table of `terrain` (a `trajectories/` stem), if this build has one.
pub fn table(terrain: &str) -> Option<Lut<'static>> {
    match terrain {
        #[cfg(mtc_gen = "march")]
        "march" => view!(march),
        #[cfg(mtc_gen = "flat")]
        "flat" => view!(flat),
        #[cfg(mtc_gen = "incline_4")]
        "incline-4" => view!(incline_4),
        #[cfg(mtc_gen = "incline_8")]
        "incline-8" => view!(incline_8),
        #[cfg(mtc_gen = "incline_15")]
        "incline-15" => view!(incline_15),
        #[cfg(mtc_gen = "incline_20")]
        "incline-20" => view!(incline_20),
        #[cfg(mtc_gen = "stairs_20x25")]
        "stairs-20x25" => view!(stairs_20x25),
        #[cfg(mtc_gen = "stairs_hw")]
        "stairs-hw" => view!(stairs_hw),
        _ => None,
    }
}

/// Known terrains with a table in this build.
pub fn available() -> impl Iterator<Item = &'static str> {
    KNOWN.iter().copied().filter(|t| table(t).is_some())
}
