//! The certificate of one planning iteration: what the planner claims, in a
//! form that a second checker can re-prove from the model alone.
//!
//! A certificate records the inputs of the iteration (model digests, the
//! desired state the plan starts from, the plan parameter `k`, timing, the
//! tracking bounds and the constants they rest on, the obstacles) and, per
//! time interval, the planner's sound upper bound of every constraint family
//! (the maximum over joints, links and obstacles). A constraint holds when
//! its bound is `≤ 0`; `margin = −upper`. When the iteration brakes
//! (`k = null`), the certificate of the plan being continued stays in force
//! and this one records why.
//!
//! `digest` is FNV-1a over the certificate's JSON with `digest` set to the
//! empty string: it detects edits and truncation (not malice: anyone can
//! recompute it — the verifier re-proves the constraints regardless).

/// The obstacle type certificates record (re-exported so that the verifier
/// reads obstacles without importing the constraint code).
pub use crate::constraints::BoxObstacle;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// The format version every certificate carries.
pub const FORMAT: &str = "waitr-certificate/1";

/// Constraint families, in the order the verifier reports them.
pub const FAMILIES: [&str; 7] = ["separation", "slip", "tip", "collision", "joint_position", "joint_velocity", "torque"];

/// The desired state at the start of the plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartState {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
}

/// One constraint family's bound over one time interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bound {
    /// Sound upper bound of the constraint value (holds iff `≤ 0`).
    pub upper: f64,
    /// `−upper`: how far from violation.
    pub margin: f64,
}

/// `x` rounded up to 7 significant decimal digits (still an upper bound, and
/// short in JSON); non-finite values are kept.
fn round_up_digits(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    let s = format!("{x:.6e}");
    let y: f64 = s.parse().expect("formatted float parses");
    if y >= x {
        return y;
    }
    // One unit in the 7th digit above `y`.
    let exp: i32 = s.split('e').nth(1).and_then(|e| e.parse().ok()).expect("exponent");
    let bumped = format!("{:.6e}", y + 10f64.powi(exp - 6));
    let z: f64 = bumped.parse().expect("formatted float parses");
    if z >= x { z } else { x }
}

impl Bound {
    /// The bound, rounded up to 7 significant digits (sound: only larger),
    /// and its margin `−upper` (exact negation).
    pub fn new(upper: f64) -> Self {
        let u = round_up_digits(upper);
        Bound { upper: u, margin: -u }
    }
}

/// Bounds of one time interval; `None` for a family that was not enforced
/// (e.g. contact constraints under the ARMOUR baseline, or collision when no
/// obstacle can be reached in that interval — then `upper` is not recorded).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntervalBounds {
    /// `[lo, hi]` in seconds since the plan's start.
    pub t: [f64; 2],
    pub separation: Option<Bound>,
    pub slip: Option<Bound>,
    pub tip: Option<Bound>,
    pub collision: Option<Bound>,
    pub joint_position: Option<Bound>,
    pub joint_velocity: Option<Bound>,
    pub torque: Option<Bound>,
}

impl IntervalBounds {
    /// Bounds in [`FAMILIES`] order.
    pub fn families(&self) -> [Option<Bound>; 7] {
        [self.separation, self.slip, self.tip, self.collision, self.joint_position, self.joint_velocity, self.torque]
    }
}

/// Tracking bounds and the constants they rest on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackingRecord {
    pub k_r: f64,
    pub v_m: f64,
    pub alpha: f64,
    pub sigma_m: f64,
    #[serde(rename = "sigma_M")]
    pub sigma_max: f64,
    pub eps: f64,
    pub eps_p: f64,
    pub eps_v: f64,
}

/// Contact parameters used (lower ends of their intervals) and the margin on
/// the normal force.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactRecord {
    pub mu_s: f64,
    pub patch_radius: f64,
    pub normal_margin: f64,
}

/// What the solver reported (informational: the bounds, not this, certify).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverRecord {
    pub name: String,
    /// The last run's status.
    pub status: String,
    /// Iterations of all runs.
    pub iterations: usize,
    /// Runs after the first (`PlannerSettings::restart_from_centre`);
    /// written only when not zero, so that certificates without restarts
    /// keep the form (and digest) they had before the field existed.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub restarts: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// Wall-clock times of the iteration (s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timings {
    pub reach: f64,
    pub optimise: f64,
    pub total: f64,
}

/// One planning iteration's certificate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Certificate {
    pub format: String,
    pub iteration: usize,
    /// `waitr` (all constraints) or `armour` (no contact constraints).
    pub method: String,
    /// Where the model came from (`builtin` or a path), for messages only.
    pub model: String,
    /// `Model::digest()`: kinematics, inertials, parameter intervals, limits.
    pub model_digest: String,
    /// `Model::planning_digest()`: contact parameters and collision boxes.
    pub planning_digest: String,
    pub start: StartState,
    /// The plan's parameter, or `null` when the iteration brakes.
    pub k: Option<Vec<f64>>,
    /// `plan` or `brake`.
    pub decision: String,
    pub t_p: f64,
    pub t_f: f64,
    pub n_t: usize,
    pub eta: Vec<f64>,
    pub tracking: TrackingRecord,
    pub contact: ContactRecord,
    pub obstacles: Vec<BoxObstacle>,
    /// One entry per time interval when `k` is set; empty when braking.
    pub intervals: Vec<IntervalBounds>,
    pub solver: SolverRecord,
    pub timings: Timings,
    pub digest: String,
}

fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

impl Certificate {
    /// The digest of everything but the digest field.
    pub fn compute_digest(&self) -> String {
        let mut c = self.clone();
        c.digest = String::new();
        fnv1a(serde_json::to_string(&c).expect("certificates serialise").as_bytes())
    }

    /// Fill in `digest`.
    pub fn seal(mut self) -> Self {
        self.digest = self.compute_digest();
        self
    }

    /// One JSON line (no trailing newline).
    pub fn to_line(&self) -> String {
        serde_json::to_string(self).expect("certificates serialise")
    }

    /// Certificates as a JSON Lines file (every line, the last included,
    /// ends in a newline).
    pub fn to_jsonl(certs: &[Certificate]) -> String {
        certs.iter().map(|c| c.to_line() + "\n").collect()
    }

    /// Parse one line of a certificate file and check its format and digest.
    ///
    /// # Errors
    /// `Input` naming `source:line` for invalid JSON, a wrong `format`, a
    /// digest that does not match, or inconsistent lengths.
    pub fn from_line(text: &str, source: &str, line: usize) -> Result<Certificate> {
        let at = || format!("{source}:{line}");
        let c: Certificate = crate::model::parse_json(text, &format!("{}: invalid certificate", at()))?;
        if c.format != FORMAT {
            return Err(Error::input(format!("{}: format: expected {FORMAT:?}, found {:?}", at(), c.format)));
        }
        let expected = c.compute_digest();
        if c.digest != expected {
            return Err(Error::input(format!("{}: digest: {} does not match the content ({expected}); the certificate was changed", at(), c.digest)));
        }
        let n = c.start.q.len();
        if c.start.qd.len() != n || c.start.qdd.len() != n || c.eta.len() != n || c.k.as_ref().is_some_and(|k| k.len() != n) {
            return Err(Error::input(format!("{}: start, eta and k must all have {n} entries", at())));
        }
        match (&c.k, c.decision.as_str()) {
            (Some(_), "plan") if c.intervals.len() == c.n_t => {}
            (None, "brake") => {}
            _ => return Err(Error::input(format!("{}: decision {:?} with k {} and {} intervals (n_t = {}) is inconsistent", at(), c.decision, if c.k.is_some() { "set" } else { "null" }, c.intervals.len(), c.n_t))),
        }
        Ok(c)
    }

    /// Parse a whole JSON Lines file. A last line without its newline means
    /// the file was cut off while being written: that is an error, never a
    /// half-read certificate.
    ///
    /// # Errors
    /// As [`Certificate::from_line`], plus an empty file or a truncated last line.
    pub fn parse_jsonl(text: &str, source: &str) -> Result<Vec<Certificate>> {
        if text.is_empty() {
            return Err(Error::input(format!("{source}: empty file (no certificates)")));
        }
        if !text.ends_with('\n') {
            let line = text.lines().count();
            return Err(Error::input(format!("{source}:{line}: truncated (the last line has no newline)")));
        }
        text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()).map(|(i, l)| Certificate::from_line(l, source, i + 1)).collect()
    }
}
