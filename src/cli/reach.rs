//! `waitr reach`: per time interval, the contact-wrench enclosure at a plan
//! `k` and the upper bounds of the three contact constraints.

use super::args::{bad_input, parse_vec, ModelArgs};
use crate::constraints::ContactConstraint;
use crate::control::TrackingBounds;
use crate::reach::{reach_iteration, ReachSettings};
use crate::trajectory::DesiredState;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct ReachArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Desired initial position (rad), one per joint.
    #[arg(long, allow_hyphen_values = true)]
    pub q0: String,
    #[arg(long, allow_hyphen_values = true)]
    pub qd0: String,
    #[arg(long, allow_hyphen_values = true)]
    pub qdd0: String,
    /// The plan parameter, each in [-1, 1].
    #[arg(long, allow_hyphen_values = true)]
    pub k: String,
    /// Relative uncertainty of every body's mass and inertia (overrides the model's).
    #[arg(long)]
    pub uncertainty: Option<f64>,
    /// Include the tracking error (`on`) or enclose the desired motion only (`off`).
    #[arg(long, default_value = "on")]
    pub tracking: String,
    /// Number of time intervals.
    #[arg(long = "n-t", default_value_t = 128)]
    pub n_t: usize,
    /// Margin on the normal force (N).
    #[arg(long, default_value_t = 0.01)]
    pub margin: f64,
    #[arg(long)]
    pub json: bool,
}

fn pair(iv: crate::interval::Interval) -> [f64; 2] {
    [iv.lo(), iv.hi()]
}

pub fn run(a: &ReachArgs) -> ExitCode {
    let run = || -> crate::Result<serde_json::Value> {
        let mut model = a.model.load()?;
        if let Some(u) = a.uncertainty {
            model = model.with_relative_uncertainty(u)?;
        }
        if !model.has_object() {
            return Err(crate::Error::input(format!("{}: the model has no object; reach needs one (see --object-link)", model.source)));
        }
        let n = model.dof();
        let start = DesiredState { q: parse_vec("--q0", &a.q0, Some(n))?, qd: parse_vec("--qd0", &a.qd0, Some(n))?, qdd: parse_vec("--qdd0", &a.qdd0, Some(n))? };
        let k = parse_vec("--k", &a.k, Some(n))?;
        if let Some((j, x)) = k.iter().enumerate().find(|(_, x)| !(-1.0..=1.0).contains(*x)) {
            return Err(crate::Error::input(format!("--k: value {} ({x}) is outside [-1, 1]", j + 1)));
        }
        let tracking = match a.tracking.as_str() {
            "on" => true,
            "off" => false,
            other => return Err(crate::Error::input(format!("--tracking: '{other}' must be on or off"))),
        };
        if a.n_t == 0 || a.n_t > 100_000 {
            return Err(crate::Error::input(format!("--n-t: {} must be between 1 and 100000", a.n_t)));
        }
        if !(a.margin.is_finite() && a.margin > 0.0) {
            return Err(crate::Error::input(format!("--margin: {} must be a positive number (N)", a.margin)));
        }
        let tb = TrackingBounds::certified(&model)?;
        let mut settings = ReachSettings::for_model(&model);
        settings.plan.n_t = a.n_t;
        settings.tracking = tracking;
        // The command prints wrench enclosures only: no input or occupancy sets.
        settings.input = false;
        settings.occupancy_generators = 0;
        let reach = reach_iteration(&model, &start, &settings, &tb)?;
        let (mu, radius) = (model.contact.mu_s.lo(), model.contact.patch_radius.lo());
        let mut intervals = Vec::new();
        let mut accel_max: f64 = 0.0;
        for iv in &reach.intervals {
            let c = ContactConstraint::new(iv, n, mu, radius, a.margin);
            let h = c.sound_upper(&k);
            let f = iv.wrench().force.slice_k(&k)?.sliced.interval();
            let m = iv.wrench().moment.slice_k(&k)?.sliced.interval();
            accel_max = accel_max.max(iv.accel_dev);
            intervals.push(serde_json::json!({
                "t": pair(iv.t), "force": f.map(pair), "moment": m.map(pair),
                "h_sep": h.sep, "h_slip": h.slip, "h_tip": h.tip, "accel_dev": iv.accel_dev,
            }));
        }
        let (ep, ev) = if tracking { (tb.eps_p, tb.eps_v) } else { (0.0, 0.0) };
        Ok(serde_json::json!({
            "model": model.source, "k": k, "eps_p": ep, "eps_v": ev, "accel_bound": accel_max,
            "t_f": settings.plan.t_f, "eta": settings.plan.eta, "n_t": settings.plan.n_t,
            "mu_s": mu, "patch_radius": radius, "margin": a.margin, "intervals": intervals,
        }))
    };
    let doc = match run() {
        Ok(d) => d,
        Err(e) => return bad_input(&e),
    };
    if a.json {
        println!("{doc}");
        return ExitCode::SUCCESS;
    }
    println!("model {}: eps_p = {:.6} rad, eps_v = {:.6} rad/s, acceleration bound ≤ {:.4} rad/s², t_f = {} s", doc["model"].as_str().unwrap_or(""), doc["eps_p"], doc["eps_v"], doc["accel_bound"].as_f64().unwrap_or(0.0), doc["t_f"]);
    println!("{:>17} {:>27} {:>11} {:>11} {:>11}", "t [s]", "force z [N]", "h_sep", "h_slip", "h_tip");
    let mut feasible = true;
    for iv in doc["intervals"].as_array().into_iter().flatten() {
        let t = &iv["t"];
        let fz = &iv["force"][2];
        let (s, sl, tp) = (iv["h_sep"].as_f64().unwrap_or(f64::NAN), iv["h_slip"].as_f64().unwrap_or(f64::NAN), iv["h_tip"].as_f64().unwrap_or(f64::NAN));
        feasible &= s <= 0.0 && sl <= 0.0 && tp <= 0.0;
        println!("[{:.4}, {:.4}] [{:>11.6}, {:>11.6}] {:>11.4e} {:>11.4e} {:>11.4e}", t[0].as_f64().unwrap_or(f64::NAN), t[1].as_f64().unwrap_or(f64::NAN), fz[0].as_f64().unwrap_or(f64::NAN), fz[1].as_f64().unwrap_or(f64::NAN), s, sl, tp);
    }
    println!("{}", if feasible { "all contact constraints hold (no separation, slip or tip) for this k" } else { "some contact constraint is not proved for this k" });
    ExitCode::SUCCESS
}
