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
    /// The paper's experiment (Table II). Not built yet: prints what the toolkit has so far.
    Experiment {
        /// Print one JSON document instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Torques, mass matrix and contact wrench at one state (numeric).
    Dynamics(waitr::cli::dynamics::DynamicsArgs),
    /// Certified mass-matrix eigenvalue bounds and the tracking bounds they give.
    CertifyModel(waitr::cli::certify_model::CertifyModelArgs),
    /// Per time interval: contact-wrench enclosures at a plan k and the contact constraint bounds.
    Reach(waitr::cli::reach::ReachArgs),
    /// A random world: start, goal and box obstacles (JSON).
    World(waitr::cli::world::WorldArgs),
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
    match cli.command {
        Command::Experiment { json } => waitr::cli::experiment::run(json),
        Command::Dynamics(a) => waitr::cli::dynamics::run(&a),
        Command::CertifyModel(a) => waitr::cli::certify_model::run(&a),
        Command::Reach(a) => waitr::cli::reach::run(&a),
        Command::World(a) => waitr::cli::world::run(&a),
        Command::Model { what: ModelCommand::Show(a) } => waitr::cli::model_show::run(&a),
    }
}
