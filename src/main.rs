//! The `waitr` command line.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "waitr", version, about = "Certified motion planning for arms carrying unsecured objects (WAITR)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The paper's experiment (Table II): random worlds, all methods, simulated on the true system.
    Experiment(waitr::cli::experiment::ExperimentArgs),
    /// Merge experiment shards into the files one run writes.
    Merge(waitr::cli::experiment::MergeArgs),
    /// The randomized soundness campaign over every enclosure (writes a report).
    Soundness(waitr::cli::soundness::SoundnessArgs),
    /// Planning-iteration timing on standard worlds (writes reports/bench/planner.md, or planner-armour.md).
    Bench(waitr::cli::bench::BenchArgs),
    /// One trial on a world: plan, simulate, write certificates, trajectory and summary.
    Plan(waitr::cli::plan::PlanArgs),
    /// Torques, mass matrix and contact wrench at one state (numeric).
    Dynamics(waitr::cli::dynamics::DynamicsArgs),
    /// Certified mass-matrix eigenvalue bounds and the tracking bounds they give.
    CertifyModel(waitr::cli::certify_model::CertifyModelArgs),
    /// Per time interval: contact-wrench enclosures at a plan k and the contact constraint bounds.
    Reach(waitr::cli::reach::ReachArgs),
    /// A random world: start, goal and box obstacles (JSON).
    World(waitr::cli::world::WorldArgs),
    /// Re-check a certificates.jsonl file with the independent verifier (exit 1 unless all are proved).
    Verify(waitr::cli::verify::VerifyArgs),
    /// Inspect a model.
    Model {
        #[command(subcommand)]
        what: ModelCommand,
    },
}

#[derive(Subcommand)]
enum ModelCommand {
    /// Bodies, masses, limits, uncertainty, object and contact frame.
    Show(waitr::cli::model_show::ModelShowArgs),
}

fn main() -> ExitCode {
    // A reader that closes the pipe early (`waitr verify F --json | head`)
    // ends the process quietly, as it does other Unix tools, instead of
    // making `println!` panic. Output files are written atomically, so none
    // is left half-written.
    #[cfg(unix)]
    // SAFETY: called first, before any thread exists; SIG_DFL is a valid disposition.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout (exit 0); a usage error is one line on stderr (exit 2).
            if !e.use_stderr() {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            let text = e.to_string();
            let first = text.lines().next().unwrap_or("error: invalid arguments");
            eprintln!("{}", first.trim_end());
            return ExitCode::from(2);
        }
    };
    // The command runs on a worker of the thread pool, so that the parallel
    // loops it starts (every planning iteration's, and the optimiser's
    // constraint values on each call) are joined from inside the pool
    // instead of being handed over from an outside thread that then waits.
    match rayon::ThreadPoolBuilder::new().build() {
        Ok(pool) => pool.install(|| dispatch(cli.command)),
        Err(_) => dispatch(cli.command),
    }
}

fn dispatch(command: Command) -> ExitCode {
    match command {
        Command::Experiment(a) => waitr::cli::experiment::run(&a),
        Command::Merge(a) => waitr::cli::experiment::run_merge(&a),
        Command::Plan(a) => waitr::cli::plan::run(&a),
        Command::Bench(a) => waitr::cli::bench::run(&a),
        Command::Soundness(a) => waitr::cli::soundness::run(&a),
        Command::Dynamics(a) => waitr::cli::dynamics::run(&a),
        Command::CertifyModel(a) => waitr::cli::certify_model::run(&a),
        Command::Reach(a) => waitr::cli::reach::run(&a),
        Command::World(a) => waitr::cli::world::run(&a),
        Command::Verify(a) => waitr::cli::verify::run(&a),
        Command::Model { what: ModelCommand::Show(a) } => waitr::cli::model_show::run(&a),
    }
}

/// The set arithmetic allocates and frees many short vectors: with glibc's
/// allocator a tenth of the experiment's time was spent there (profile), and
/// mimalloc ran the same trials 10–13 % faster (both binaries side by side).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
