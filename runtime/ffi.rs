//! Raw bindings to the generated C in `generated/<folder>/`, one module per compiled folder
//! (see `build.rs`). Use the safe wrappers in the layer modules instead of these directly.
include!(concat!(env!("OUT_DIR"), "/generated_mods.rs"));
