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
enum Cmd {}

pub fn run(a: Args) -> Result<()> {
    match a.cmd {}
}
