//! `waitr world`: a random world (start, goal, obstacles) written as JSON.

use super::args::{bad_input, ModelArgs};
use crate::experiment::{random_world, WorldSettings};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct WorldArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Seed of the world (ChaCha8).
    #[arg(long)]
    pub seed: u64,
    /// Number of box obstacles.
    #[arg(long, default_value_t = 10)]
    pub obstacles: usize,
    /// Smallest obstacle side length (m).
    #[arg(long = "side-min", default_value_t = 0.01)]
    pub side_min: f64,
    /// Largest obstacle side length (m).
    #[arg(long = "side-max", default_value_t = 0.05)]
    pub side_max: f64,
    /// Start and goal: the robust controller holds either with at most this
    /// share of every torque limit (`inf` skips the test).
    #[arg(long = "hold-factor", default_value_t = 0.9)]
    pub hold_factor: f64,
    /// Output file (written atomically).
    #[arg(long)]
    pub out: String,
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &WorldArgs) -> ExitCode {
    let run = || -> crate::Result<serde_json::Value> {
        let model = a.model.load()?;
        if !model.has_object() {
            return Err(crate::Error::input(format!("{}: the model has no object; worlds need one (see --object-link)", model.source)));
        }
        let settings = WorldSettings { obstacles: a.obstacles, side_min: a.side_min, side_max: a.side_max, hold_factor: a.hold_factor, ..WorldSettings::default() };
        settings.check().map_err(|e| crate::Error::input(format!("--obstacles/--side-min/--side-max/--hold-factor: {}", e.message().trim_start_matches("world settings: "))))?;
        let t0 = std::time::Instant::now();
        let world = random_world(&model, a.seed, &settings)?;
        world.validate(&model, &a.out)?;
        world.save(std::path::Path::new(&a.out))?;
        Ok(serde_json::json!({
            "out": a.out, "seed": a.seed, "obstacles": world.obstacles.len(), "side_min": a.side_min, "side_max": a.side_max,
            "distance": world.distance(&model), "seconds": t0.elapsed().as_secs_f64(), "start": world.start, "goal": world.goal,
        }))
    };
    let doc = match run() {
        Ok(d) => d,
        Err(e) => return bad_input(&e),
    };
    if a.json {
        println!("{doc}");
    } else {
        println!(
            "world seed {}: {} obstacles (sides {}–{} m), ‖goal − start‖∞ = {:.3} rad, written to {}",
            a.seed, doc["obstacles"], a.side_min, a.side_max, doc["distance"].as_f64().unwrap_or(f64::NAN), a.out
        );
    }
    ExitCode::SUCCESS
}
