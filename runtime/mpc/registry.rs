//! Terrain registry: the MPC code compiled into this build, one [`Entry`] per terrain folder of
//! `generated/` that holds the MPC codegen (listed by `build.rs`; with `MTC_TERRAINS=flat` only
//! `flat` is here, and [`find`] reports the others as not compiled in).

/// A CasADi-generated C function: `f(arg, res, iw, w, mem) -> 0 on success`.
pub type CasadiFn = unsafe extern "C" fn(*mut *const f64, *mut *mut f64, *mut i64, *mut f64, i32) -> i32;
/// Its work-size query: `(sz_arg, sz_res, sz_iw, sz_w)`.
pub type CasadiWork = unsafe extern "C" fn(*mut i64, *mut i64, *mut i64, *mut i64) -> i32;

/// The generated MPC of one terrain.
pub struct Entry {
    /// Terrain name (folder / trajectories stem), e.g. `incline-8`.
    pub name: &'static str,
    /// `mtc_<ident>_mpc_consts` (layout: [`super::problem::Consts`]).
    pub consts: fn() -> &'static [f64],
    /// `mtc_<ident>_mpc_data`: problem data of one tick.
    pub data: CasadiFn,
    /// Work sizes of `data`.
    pub data_work: CasadiWork,
}

macro_rules! mpc_entry {
    ($ident:ident, $name:expr, $consts:ident, $data:ident, $data_work:ident) => {
        Entry {
            name: $name,
            consts: || unsafe { &*std::ptr::addr_of!(crate::ffi::$ident::$consts) },
            data: crate::ffi::$ident::$data,
            data_work: crate::ffi::$ident::$data_work,
        }
    };
}

/// Every terrain MPC compiled into this build, sorted by name.
pub static TERRAINS: &[Entry] = include!(concat!(env!("OUT_DIR"), "/mpc_registry.rs"));

/// The entry for `name`, or the list of compiled terrains.
pub fn find(name: &str) -> Result<&'static Entry, String> {
    TERRAINS.iter().find(|e| e.name == name).ok_or_else(|| {
        let names: Vec<&str> = TERRAINS.iter().map(|e| e.name).collect();
        format!("terrain {name:?}: no MPC compiled in (compiled: {}; build with MTC_TERRAINS unset or including it, after `mtc gen`)", if names.is_empty() { "none".to_string() } else { names.join(", ") })
    })
}
