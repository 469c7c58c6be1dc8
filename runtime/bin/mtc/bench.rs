//! `mtc bench ...`: speed benchmarks. Each reports medians (and ratios against the reference
//! measured in the same run); its last line is the headline figure (`speedup: X`, `lut_ns: X`, ...).
//! Each variant delegates to the module of the part it measures.
use clap::{Args as ClapArgs, Subcommand};
use mtc::error::Result;

#[derive(ClapArgs)]
pub struct Args {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Simulator in lockstep over loopback UDP with a PD controller; last line `realtime_factor: X`.
    Sim(crate::sim::BenchArgs),
}

pub fn run(a: Args) -> Result<()> {
    match a.cmd {
        Cmd::Sim(b) => crate::sim::bench(b),
    }
}
