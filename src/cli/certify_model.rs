//! `waitr certify-model`: certified `σ_m`, `σ_M` and the tracking bounds.

use super::args::{bad_input, ModelArgs};
use crate::control::{Gains, TrackingBounds};
use crate::dynamics::{eigen_bounds_cached, CacheStatus, EigenBoundOptions, EigenCertificate, EIGEN_FORMAT};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct CertifyModelArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// `K_r` of the controller.
    #[arg(long, default_value_t = 5.0)]
    pub k_r: f64,
    /// `V_M` of the controller.
    #[arg(long, default_value_t = 1e-2)]
    pub v_m: f64,
    /// `α` of the controller.
    #[arg(long, default_value_t = 1.0)]
    pub alpha: f64,
    /// Recompute even if a matching cache exists.
    #[arg(long)]
    pub no_cache: bool,
    /// Write the certificate to this file (for the built-in model's embedded cache).
    #[arg(long)]
    pub write: Option<String>,
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &CertifyModelArgs) -> ExitCode {
    let model = match a.model.load() {
        Ok(m) => m,
        Err(e) => return bad_input(&e),
    };
    let gains = Gains { k_r: a.k_r, v_m: a.v_m, alpha: a.alpha };
    let cache = if a.no_cache || a.model.model == "builtin" { None } else { Some(std::path::PathBuf::from(format!("{}.eigen.json", a.model.model))) };
    let opts = EigenBoundOptions::default();
    let result = if a.no_cache {
        Ok((crate::dynamics::certify_eigen_bounds(&model, &opts), CacheStatus::Computed))
    } else {
        eigen_bounds_cached(&model, cache.as_deref(), &opts)
    };
    let (bound, status) = match result {
        Ok(b) => b,
        Err(e) => return bad_input(&e),
    };
    if let Err(e) = bound.require_positive(&model.source) {
        return bad_input(&e);
    }
    let tb = match TrackingBounds::new(gains, bound.sigma_m, bound.sigma_max) {
        Ok(t) => t,
        Err(e) => return bad_input(&crate::Error::input(format!("--k-r/--v-m/--alpha: {}", e.message()))),
    };
    if let Some(path) = &a.write {
        let cert = EigenCertificate { format: EIGEN_FORMAT.into(), model_digest: model.digest(), bound: bound.clone() };
        if let Err(e) = std::fs::write(path, serde_json::to_string_pretty(&cert).expect("serialisable") + "\n") {
            return bad_input(&crate::Error::input(format!("{path}: cannot write: {e}")));
        }
    }
    let gap = |certified: f64, sampled: f64| (sampled - certified).abs() / sampled.abs();
    let source = match status {
        CacheStatus::Builtin => "embedded certificate",
        CacheStatus::File => "cached certificate",
        CacheStatus::Computed => "computed now",
    };
    if a.json {
        let doc = serde_json::json!({
            "model": model.source, "model_digest": model.digest(), "source": source,
            "sigma_m": bound.sigma_m, "sigma_M": bound.sigma_max,
            "eps": tb.eps, "eps_p": tb.eps_p, "eps_v": tb.eps_v, "robust_extra": tb.robust_extra,
            "gains": gains,
            "sampled_min": bound.sampled_min, "sampled_max": bound.sampled_max,
            "gap_min": gap(bound.sigma_m, bound.sampled_min), "gap_max": gap(bound.sigma_max, bound.sampled_max),
            "structural": {"sigma_m": bound.structural_min, "sigma_M": bound.structural_max},
            "search": {"sigma_m": bound.search_min, "sigma_M": bound.search_max, "boxes": bound.boxes, "leaves": bound.leaves},
            "seconds": bound.seconds,
        });
        println!("{doc}");
    } else {
        println!("model {} (digest {}), {source}", model.source, model.digest());
        println!("sigma_m = {:.6}  (sampled minimum {:.6}, gap {:.3} %)", bound.sigma_m, bound.sampled_min, 100.0 * gap(bound.sigma_m, bound.sampled_min));
        println!("sigma_M = {:.6}  (sampled maximum {:.6}, gap {:.3} %)", bound.sigma_max, bound.sampled_max, 100.0 * gap(bound.sigma_max, bound.sampled_max));
        println!("  structural bounds [{:.6}, {:.6}]; branch and bound [{:.6}, {:.6}] over {} boxes ({} leaves) in {:.2} s", bound.structural_min, bound.structural_max, bound.search_min, bound.search_max, bound.boxes, bound.leaves, bound.seconds);
        println!("K_r = {}, V_M = {}, alpha = {}: eps = {:.6}, eps_p = {:.6} rad, eps_v = {:.6} rad/s", gains.k_r, gains.v_m, gains.alpha, tb.eps, tb.eps_p, tb.eps_v);
    }
    ExitCode::SUCCESS
}
