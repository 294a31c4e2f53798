//! The `armctl` command line. Thin: it parses, calls the core library and presents.

mod demo;
mod plot;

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
    /// Reproduce the paper's planning steps for a three-joint move; print them and plot them.
    Demo {
        /// Folder the figures (PNG and SVG) are written to.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo { out } => demo::run(&out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("armctl: {e}");
            ExitCode::FAILURE
        }
    }
}
