//! The `armctl` command line.

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "armctl", version, about = "Motion control for robot manipulators")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce the paper's planning steps for a three-joint move and plot them.
    Demo,
}

fn main() {
    let cli = Cli::parse();
    match cli.command {
        Command::Demo => println!("demo: not yet"),
    }
}
