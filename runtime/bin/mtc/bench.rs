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
    /// Stance-ankle MPC: reference (sqpmethod+qrqp) vs default solver, median/p99, speedup.
    #[command(after_help = "Example:\n  mtc bench mpc --terrain flat --cases 1000")]
    Mpc {
        /// Terrain (compiled in).
        #[arg(long, default_value = "flat")]
        terrain: String,
        /// Random feasible cases (same inputs for both solvers).
        #[arg(long, default_value_t = 1000)]
        cases: usize,
        /// JSON summary (the last line stays `speedup: X`).
        #[arg(long)]
        json: bool,
    },
}

pub fn run(a: Args) -> Result<()> {
    match a.cmd {
        Cmd::Mpc { terrain, cases, json } => crate::mpc::bench(&terrain, cases, json),
    }
}
