//! `armctl plan`: a synchronised plan from JSON (a file or standard input), as JSON on stdout;
//! the parsing and planning are [`armctl_cli::plan_json`]. A refusal goes to stderr as
//! `{"error": {...}}` with exit code 1 (the planner refused) or 2 (the input is not a problem).

use armctl_cli::plan_json::{input_error, plan_text, Refusal};
use serde_json::{json, Value};
use std::io::Read;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `armctl plan`.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// The problem as JSON; `-` or nothing reads standard input.
    pub input: Option<PathBuf>,
    /// Indent the output.
    #[arg(long)]
    pub pretty: bool,
}

fn read_input(args: &PlanArgs) -> Result<String, Refusal> {
    let mut s = String::new();
    match &args.input {
        Some(p) if p.as_os_str() != "-" => std::fs::read_to_string(p)
            .map_err(|e| input_error("io", format!("{}: {e}", p.display()), json!({}))),
        _ => std::io::stdin()
            .read_to_string(&mut s)
            .map(|_| s)
            .map_err(|e| input_error("io", format!("standard input: {e}"), json!({}))),
    }
}

/// Run the command: the plan on stdout, or the refusal on stderr.
pub fn main(args: &PlanArgs) -> ExitCode {
    let result = read_input(args).and_then(|text| plan_text(&text));
    let show = |v: &Value| {
        if args.pretty {
            serde_json::to_string_pretty(v)
        } else {
            serde_json::to_string(v)
        }
        .unwrap_or_default()
    };
    match result {
        Ok(v) => {
            println!("{}", show(&v));
            ExitCode::SUCCESS
        }
        Err(Refusal { code, body }) => {
            eprintln!("{}", show(&body));
            ExitCode::from(code)
        }
    }
}
