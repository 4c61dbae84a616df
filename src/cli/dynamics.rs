//! `waitr dynamics`: torques, mass matrix and contact wrench at one state.

use super::args::{bad_input, parse_vec, ModelArgs};
use crate::dynamics::{mass_matrix, rnea, RneaInput};
use crate::spatial::Float;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct DynamicsArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Joint angles (rad), one per joint, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    pub q: String,
    /// Joint velocities (rad/s).
    #[arg(long, allow_hyphen_values = true)]
    pub qd: String,
    /// Joint accelerations (rad/s²).
    #[arg(long, allow_hyphen_values = true)]
    pub qdd: String,
    /// Print one JSON document.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &DynamicsArgs) -> ExitCode {
    let model = match a.model.load() {
        Ok(m) => m,
        Err(e) => return bad_input(&e),
    };
    let n = model.dof();
    let parsed = (|| Ok::<_, crate::Error>((parse_vec("--q", &a.q, Some(n))?, parse_vec("--qd", &a.qd, Some(n))?, parse_vec("--qdd", &a.qdd, Some(n))?)))();
    let (q, qd, qdd) = match parsed {
        Ok(v) => v,
        Err(e) => return bad_input(&e),
    };
    let params = model.nominal_params(&Float);
    let out = rnea(&Float, &model, &params, &RneaInput { q: &q, qd: &qd, qd_aux: None, qdd: &qdd, gravity: true });
    let m = mass_matrix(&model, &q);
    if a.json {
        let mut doc = serde_json::json!({ "model": model.source, "tau": out.tau, "mass_matrix": m });
        if let Some((f, mo)) = out.contact {
            doc["contact_wrench"] = serde_json::json!({ "force": f, "moment": mo, "frame": model.object.as_ref().map(|o| o.joint_name.clone()) });
        }
        println!("{doc}");
    } else {
        println!("model: {} ({} joints)", model.source, n);
        println!("tau [N m]: {}", fmt(&out.tau));
        println!("mass matrix [kg m^2]:");
        for row in &m {
            println!("  {}", fmt(row));
        }
        match out.contact {
            Some((f, mo)) => {
                println!("contact wrench on the object, in the contact frame:");
                println!("  force [N]:    {}", fmt(&f));
                println!("  moment [N m]: {}", fmt(&mo));
            }
            None => println!("no object: no contact wrench"),
        }
    }
    ExitCode::SUCCESS
}

pub fn fmt(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:>12.6}")).collect::<Vec<_>>().join(" ")
}
