//! The `armctl` command line. Thin: it parses, calls the core library and presents.

mod demo;
mod plot;
mod sweep;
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
    /// The controller benchmark over a grid of move sets, payloads, media and noise levels, on
    /// every core: six controllers (a step PID, PID on the fixed plan, abort and hold, computed
    /// torque with the exact model, the paper's adaptive scheme, and with gravity feed-forward)
    /// each from the identical plant state. Prints the tables, writes one CSV row per run.
    /// Payloads are λ = m/m_crit, m_crit the lightest payload that makes a move's nominal plan
    /// infeasible for the true arm.
    ///
    /// Example: `armctl sweep --payloads 0,1.5,2.5 --media air,water --contenders b,e --csv out/sweep.csv`
    Sweep {
        /// Payloads λ = m/m_crit, comma-separated.
        #[arg(long, default_value = "0,0.5,0.9,1.5,2.5")]
        payloads: String,
        /// Media, comma-separated: air, water.
        #[arg(long, default_value = "air,water")]
        media: String,
        /// Tachometer noise levels (fraction of the speed), comma-separated.
        #[arg(long, default_value = "0.2")]
        noise: String,
        /// Moves per set, comma-separated (1: a single move; 2, 3: chained).
        #[arg(long, default_value = "1,1,1,2,2,3")]
        sets: String,
        /// Controllers: all, or letters a–f comma-separated.
        #[arg(long, default_value = "all")]
        contenders: String,
        /// Where the CSV goes.
        #[arg(long, default_value = "out/sweep.csv")]
        csv: PathBuf,
        /// Seed of the move sets.
        #[arg(long, default_value_t = 20261214)]
        seed: u64,
        /// Threads (default: every core).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
}

fn main() -> ExitCode {
    // A reader that stops early (`armctl sweep | head`) closes the pipe: end quietly, as a Unix
    // tool does, rather than panic on the next write.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo { out, plan_only: true } => walkthrough::run(&out),
        Command::Demo { out, plan_only: false } => demo::run_demo(&out),
        Command::Sweep { payloads, media, noise, sets, contenders, csv, seed, threads, quiet } => (|| {
            let grid = sweep::Grid {
                arm: "vicarm".into(),
                start: demo::START.to_vec(),
                legs: sweep::parse_list("--sets", &sets)?,
                payloads: sweep::parse_list("--payloads", &payloads)?,
                media: sweep::parse_media(&media)?,
                noise: sweep::parse_list("--noise", &noise)?,
                contenders: sweep::parse_contenders(&contenders)?,
                seed,
                threads,
                progress: !quiet,
            };
            sweep::run(&grid, &csv)
        })(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("armctl: {e}");
            ExitCode::FAILURE
        }
    }
}
