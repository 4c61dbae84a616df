//! Degree-5 Bernstein plans (MATH §3): from the desired state `(q0, q̇0, q̈0)`
//! to rest at `q0 + η k` at `t_f`, with `s = t / t_f`:
//!
//! `q_d(t) = q0 + q̇0 t_f a(s) + q̈0 t_f² b(s) + η k c(s)` where
//! `a = s − 6s³ + 8s⁴ − 3s⁵`, `b = (s² − 3s³ + 3s⁴ − s⁵)/2`, `c = 10s³ − 15s⁴ + 6s⁵`
//! (the Bernstein form with `β0 = q0`, `β1 = q0 + t_f q̇0/5`,
//! `β2 = q0 + 2t_f q̇0/5 + t_f² q̈0/20`, `β3 = β4 = β5 = q0 + ηk`, regrouped).

/// Coefficients of `a`, `b`, `c` in powers `s^0 … s^5`.
pub const A: [f64; 6] = [0.0, 1.0, 0.0, -6.0, 8.0, -3.0];
pub const B: [f64; 6] = [0.0, 0.0, 0.5, -1.5, 1.5, -0.5];
pub const C: [f64; 6] = [0.0, 0.0, 0.0, 10.0, -15.0, 6.0];

/// Timing and scaling of every plan (MATH §3 defaults).
#[derive(Clone, Debug, PartialEq)]
pub struct PlanSettings {
    /// Planning time and execution time of one plan (s).
    pub t_p: f64,
    /// Duration of a plan including its braking half (s).
    pub t_f: f64,
    /// Number of time intervals of the reachable sets.
    pub n_t: usize,
    /// Range `η_j` of the end-position offset per joint (rad).
    pub eta: Vec<f64>,
}

impl PlanSettings {
    pub fn for_joints(n: usize) -> Self {
        PlanSettings { t_p: 1.0, t_f: 2.0, n_t: 128, eta: vec![std::f64::consts::PI / 72.0; n] }
    }
}

/// The desired state a plan starts from.
#[derive(Clone, Debug, PartialEq)]
pub struct DesiredState {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
}

impl DesiredState {
    pub fn at_rest(q: Vec<f64>) -> Self {
        let n = q.len();
        DesiredState { q, qd: vec![0.0; n], qdd: vec![0.0; n] }
    }
}

/// One plan: the desired state it starts from, the parameter `k ∈ [−1, 1]^n`.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub start: DesiredState,
    pub k: Vec<f64>,
    pub t_f: f64,
    pub eta: Vec<f64>,
}

/// `Σ c_m s^m` and its first two derivatives in `s`.
pub fn poly3(c: &[f64; 6], s: f64) -> (f64, f64, f64) {
    let mut p = 0.0;
    let mut d1 = 0.0;
    let mut d2 = 0.0;
    for m in (0..6).rev() {
        p = p * s + c[m];
        if m >= 1 {
            d1 = d1 * s + m as f64 * c[m];
        }
        if m >= 2 {
            d2 = d2 * s + (m * (m - 1)) as f64 * c[m];
        }
    }
    (p, d1, d2)
}

impl Plan {
    /// # Panics
    /// If the vectors' lengths differ or `t_f ≤ 0`.
    #[track_caller]
    pub fn new(start: DesiredState, k: Vec<f64>, settings: &PlanSettings) -> Self {
        let n = start.q.len();
        assert!(start.qd.len() == n && start.qdd.len() == n && k.len() == n && settings.eta.len() == n, "Plan::new: lengths");
        assert!(settings.t_f > 0.0, "Plan::new: t_f must be positive");
        Plan { start, k, t_f: settings.t_f, eta: settings.eta.clone() }
    }

    pub fn dof(&self) -> usize {
        self.k.len()
    }

    /// Desired position, velocity, acceleration at time `t` (clamped to
    /// `[0, t_f]`: after `t_f` the plan rests at its end).
    pub fn eval(&self, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let tf = self.t_f;
        let s = (t / tf).clamp(0.0, 1.0);
        let (a, da, dda) = poly3(&A, s);
        let (b, db, ddb) = poly3(&B, s);
        let (c, dc, ddc) = poly3(&C, s);
        let n = self.dof();
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for j in 0..n {
            let (v0, a0, ek) = (self.start.qd[j], self.start.qdd[j], self.eta[j] * self.k[j]);
            q[j] = self.start.q[j] + v0 * tf * a + a0 * tf * tf * b + ek * c;
            qd[j] = v0 * da + a0 * tf * db + ek * dc / tf;
            qdd[j] = v0 * dda / tf + a0 * ddb + ek * ddc / (tf * tf);
        }
        (q, qd, qdd)
    }
}
