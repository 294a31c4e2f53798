//! The `armctl` command line. Thin: it parses, calls the core library and presents.

mod demo;
mod figures;
mod plan_cmd;
mod plot;
mod robot_sim;
mod rt_cmd;
mod run_cmd;
mod sweep;

// the scenario reader is library code (tests and the fuzz target call it); `crate::scenario` is it
use armctl_cli::scenario;
mod walkthrough;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "armctl",
    version,
    about = "Motion control for robot manipulators, after Blanchard's 1976 MIT working paper",
    long_about = "Motion control for robot manipulators, after D. C. Blanchard's 1976 MIT AI Lab working paper \
\"Digital Control of a Six-Axis Manipulator\": a synchronised minimum-time joint planner, a PID servo with a \
tracking supervisor that replans when the arm cannot follow, and a simulated arm (drives, friction, backlash, \
brakes, payload, a water tank, noisy sensors) to try them on. Units are SI throughout: rad, rad/s, rad/s², \
m, kg, N·m, s.",
    after_help = "Examples:
  $ armctl demo
  $ armctl run examples/scenarios/paper.toml --out out/paper
  $ armctl sweep --sets 1 --payloads 0,2.5 --contenders b,e --csv out/sweep.csv
  $ echo '{\"position\":[0,0],\"target_position\":[0.5,-0.2],\"max_velocity\":[1,1],\"max_acceleration\":[2,2]}' | armctl plan"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce the paper's experiment on the simulated VIC-ARM: an unannounced payload, 20 %
    /// velocity noise, stiction and backlash; the alarm, the hover, the replan of every joint,
    /// all arriving together. Prints a report and writes the twelve figures of Appendix A and an
    /// overview (PNG and SVG), and the run log (CSV and MCAP).
    #[command(
        after_help = "Examples:\n  $ armctl demo --out out/demo\n  $ armctl demo --plan-only --out out/plan"
    )]
    Demo {
        /// Folder the figures (and the run log) are written to.
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
        /// Only the planning walk-through of chapter 5 (the two planning steps, open loop).
        #[arg(long)]
        plan_only: bool,
    },
    /// The controller benchmark over a grid of move sets, payloads, media and noise levels, on
    /// every core: seven controllers (a step PID, PID on the fixed plan, abort and hold,
    /// computed torque with the exact model, the paper's adaptive scheme, with gravity
    /// feed-forward, and with the no-overspeeding rule on its replans)
    /// each from the identical plant state. Prints the tables, writes one CSV row per run.
    /// Payloads are λ = m/m_crit, m_crit the lightest payload that makes a move's nominal plan
    /// infeasible for the true arm.
    #[command(
        after_help = "Examples:\n  $ armctl sweep --sets 1,2 --payloads 0,1.5,2.5 --media air,water --contenders b,e --csv out/sweep.csv\n  $ armctl sweep --quiet --threads 1 --sets 1 --payloads 2.5 --noise 0.05,0.2"
    )]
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
        /// Controllers: all, or letters a–g comma-separated.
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
    /// Run a scenario file: an arm, a payload, a medium, a plant, a controller and moves; write
    /// its log (CSV and MCAP) as it runs, print a report and draw its figures.
    #[command(
        long_about = "Run a scenario file (TOML) against the simulated arm, write the run log as it goes and print a \
report per move: time-to-go, alarms and replans with their estimated slopes, arrivals and final errors. The \
figures (PNG and SVG: the overview, and each moving joint's velocity and cumulative error) go beside the log.

The scenario is checked whole before anything runs: an unknown key, a wrong type, a missing key, a value out \
of range or a move the planner refuses is reported with the file, line, column, key and reason (exit code 2).

Tables (all but [arm] and [[moves]] optional; SI units):
  [arm]         model = \"vicarm\" | \"puma560\" | \"stanford\", or urdf = \"file.urdf\" (beside the scenario), \
tip_link; start = [rad...]
  [payload]     mass (kg), com = [x, y, z] (m, flange frame), inertia = [ixx, iyy, izz, ixy, iyz, ixz] (kg·m², about the com)
  [medium]      a water tank: min, max = [x, y, z] (m, base frame), linear_drag (N·s/m), quadratic_drag (N·s²/m²)
  [plant]       dt (s, the control period too), seed, substeps, backlash_substeps, current_limit, back_emf, armature, viscous, coulomb, \
stiction, backlash, backlash_frequency (Hz), backlash_damping_ratio, end_stops, end_stop_frequency (Hz), end_stop_damping_ratio
  [plant.sensors] side = \"motor\" | \"link\", encoder_counts (0: exact), velocity_noise (fraction), \
velocity_noise_floor (rad/s), delay_ticks
  [plant.brakes]  enabled, engaged_at_start, release_on_command, release_threshold (N·m)
  [controller]  gains = \"tuned\" | \"paper\" | \"custom\" (+ custom_gains = [{proportional, integral, derivative}, ...]), \
max_velocity, max_acceleration, max_torque, alarm_error, max_torque_rate (N·m/s), max_jerk (rad/s³: plans third order; \
without it, third order where max_torque_rate is given) (one per joint), acceleration_margin, saturation_ticks, stall_ticks, stale_after (s), \
arrival_position (rad), arrival_velocity (rad/s)
  [controller.servo]      integral = \"strict\" | \"averaged\", integral_horizon (s), strict_integral_when_holding, \
smoothing = \"off\" | \"velocity_input\" | \"command_output\", smoothing_memory, velocity = \"tachometer\" | \
\"encoder_difference\" | \"observer\", feedforward_acceleration, feedforward_gravity, model_feedforward, payload_feedforward, \
gain_schedule, coupled_feedback, coupled_rate_limit (fraction of the control rate), bumpless_time_constant (s), integral_deadband (rad), integral_closing_horizon (s)
  [controller.supervisor] enabled, action = \"replan\" | \"abort_and_hold\", ease, min_fraction, max_replans, \
replan_latency (s), forbid_overspeed, min_samples, state_samples
  [controller.plan]       synchronization = \"paper\" | \"exact\", shape = \"spread\" | \"trapezoid\", daring_fraction, \
reject_illogical, forbid_overspeed
  [run]         max_duration (s, default 30), stop_when_settled (default true), settle (s, default 0.3)
  [[moves]]     target = [rad...] or pose = { position = [m...], rpy = [rad...] | quaternion = [w, x, y, z] }; \
velocity = [rad/s...] (arriving, default rest); at (s, default 0: chained after the moves before); label
  [[changes]]   at (s) and one of: payload = {mass, com, inertia}, drop_payload = true, medium = {min, max, ...}, \
leave_medium = true, brakes = true | false

The log goes into --out DIR: ticks.csv (one row per tick, one column per joint and quantity, units in the \
header), events.csv (time, tick, kind, move, joint, fields as JSON) and run.mcap (JSON-schema channels \
/joint_state, /setpoint, /tracking_error, /command, /events, for Foxglove and PlotJuggler). Both are flushed \
every 100 ticks (0.1 s of plant time; never by wall time, so that a run's files are the same bytes on any machine): \
a run killed at any moment leaves files that read back to the last flush.",
        after_help = "Examples:
  $ armctl run examples/scenarios/paper.toml --out out/paper
  $ armctl run examples/scenarios/pick_and_place.toml --check
  $ armctl run examples/scenarios/payload_drop.toml --out out/drop --progress"
    )]
    Run(run_cmd::RunArgs),
    /// Run a scenario in real time on the built-in plant: the controller at its period by
    /// absolute deadlines (clock_nanosleep, TIMER_ABSTIME), optionally under SCHED_FIFO with
    /// memory locked and the thread pinned; prints each tick's wake-up latency and compute time
    /// (median, 99th, 99.9th percentile, max) and the deadlines missed. A tick that overruns the
    /// deadline after next skips the deadlines it passed, the plant held on the last command
    /// through them; the controller faults (missed_ticks) when the gap exceeds a period plus its
    /// stale_after while it follows a move.
    #[command(
        after_help = "Examples:\n  $ armctl rt examples/scenarios/paper.toml --duration 1\n  $ armctl rt examples/scenarios/rt_to_and_fro.toml --duration 2 --priority 80 --lock-memory --cpu 0 --json out/rt.json"
    )]
    Rt(rt_cmd::RtArgs),
    /// Plan a synchronised move from JSON (a file or standard input) and print the plan as JSON.
    #[command(
        long_about = "Plan a synchronised move of N joints from JSON and print the plan as JSON, for scripts.

Input (rad, rad/s, rad/s²): {\"position\": [...], \"target_position\": [...], \"max_velocity\": [...], \
\"max_acceleration\": [...]} and optionally \"velocity\", \"target_velocity\" (default rest), \"min_position\", \
\"max_position\" (null entries: unbounded) and \"options\": {\"synchronization\": \"paper\" | \"exact\", \
\"shape\": \"spread\" | \"trapezoid\", \"daring_fraction\", \"reject_illogical\", \"forbid_overspeed\"}.

Output (\"order\": 2): the duration (s), whether it was extended and whether it is daring, and per joint its \
minimum time, blocked interval, relaxed / daring / overspeed flags, final position and velocity, extremes and \
segments (start_time, duration, position, velocity, acceleration: constant-acceleration pieces from the start state).

Third order: with \"max_jerk\" (rad/s³, one per joint) the move is planned jerk-limited, from \"acceleration\" \
to \"target_acceleration\" (rad/s², default zeros; without max_jerk a nonzero one is refused). The options \
\"shape\", \"daring_fraction\" and \"forbid_overspeed\" are refused there unless left at their defaults. \
Output (\"order\": 3): the duration, whether it was extended, and per joint its minimum time, blocked intervals \
(a list of [from, to]), relaxed flag, final position, velocity and acceleration, extremes and segments: rows \
[start_time, position, velocity, acceleration, jerk], constant-jerk pieces from the start state, each until \
the next row's start_time (the last until the joint's duration).

A refusal is printed on stderr as {\"error\": {\"source\": \"planner\", \"kind\", \"variant\", \"joint\", \
\"message\", ...its numbers}} with exit code 1; input that is not a problem (bad JSON, unknown or missing \
keys, lengths that differ) as {\"error\": {\"source\": \"input\", ...}} with exit code 2.",
        after_help = "Examples:
  $ armctl plan examples/plan/three_joints.json --pretty
  $ echo '{\"position\":[0,0],\"target_position\":[0.5,-0.2],\"max_velocity\":[1,1],\"max_acceleration\":[2,2]}' | armctl plan
  $ echo '{\"position\":[0],\"target_position\":[0.3],\"max_velocity\":[1],\"max_acceleration\":[2],\"max_jerk\":[10]}' | armctl plan"
    )]
    Plan(plan_cmd::PlanArgs),
    /// Serve the built-in plant as a robot over UDP: a state packet each period, the newest
    /// valid torque packet applied, the brakes engaged by a watchdog when torques stop coming
    /// (docs/network_robot.md). Prints the address bound on the first line, its counters at exit.
    #[command(
        after_help = "Examples:\n  $ armctl robot-sim --arm puma560 --duration 0.5\n  $ armctl robot-sim --bind 127.0.0.1:0 --drop 0.01 --seed 3 --duration 0.5 --report robot.json"
    )]
    RobotSim(robot_sim::RobotSimArgs),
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
        Command::Demo {
            out,
            plan_only: true,
        } => walkthrough::run(&out),
        Command::Demo {
            out,
            plan_only: false,
        } => demo::run_demo(&out),
        Command::Run(args) => return run_cmd::main(&args),
        Command::Rt(args) => return rt_cmd::main(&args),
        Command::Plan(args) => return plan_cmd::main(&args),
        Command::RobotSim(args) => return robot_sim::main(&args),
        Command::Sweep {
            payloads,
            media,
            noise,
            sets,
            contenders,
            csv,
            seed,
            threads,
            quiet,
        } => (|| {
            let grid = sweep::Grid {
                arm: "vicarm".into(),
                start: demo::scenario()?.start,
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
