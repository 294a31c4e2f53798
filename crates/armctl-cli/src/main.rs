//! The `armctl` command line. Thin: it parses, calls the core library and presents.

mod demo;
mod plot;
mod walkthrough;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "armctl", version, about = "Motion control for robot manipulators")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce the paper's experiment on the simulated VIC-ARM: an unannounced payload, 20 %
    /// velocity noise, stiction and backlash; the alarm, the hover, the replan of every joint,
    /// all arriving together. Prints a report and writes the twelve figures of Appendix A and an
    /// overview (PNG and SVG).
    ///
    /// Example: `armctl demo --out out/demo`
    Demo {
        /// Folder the figures (and the run log) are written to.
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
        /// Only the planning walk-through of chapter 5 (the two planning steps, open loop).
        #[arg(long)]
        plan_only: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo { out, plan_only: true } => walkthrough::run(&out),
        Command::Demo { out, plan_only: false } => demo::run_demo(&out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("armctl: {e}");
            ExitCode::FAILURE
        }
    }
}
