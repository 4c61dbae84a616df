//! Tracking-error bounds of the robust controller (MATH §4, WAITR Lemma 5)
//! and the bounds that follow from them: on the applied input and on the
//! actual acceleration (MATH §5a). Every number is rounded upward.
//! Proofs: `proofs/control_tracking.md`, `proofs/control_input_bound.md`,
//! `proofs/control_acceleration_bound.md`.

use crate::error::{Error, Result};
use crate::interval::round::{add_up, div_down, div_up, mul_down, mul_up, sqrt_down, sqrt_up, sub_down, sub_up};

/// Gains of the robust passivity-based controller.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Gains {
    /// `K_r` (the same on every joint).
    pub k_r: f64,
    /// Level `V_M` of the invariant set `V(r) ≤ V_M`.
    pub v_m: f64,
    /// Decay rate `α` of the robust term.
    pub alpha: f64,
}

impl Default for Gains {
    fn default() -> Self {
        Gains { k_r: 5.0, v_m: 1e-2, alpha: 1.0 }
    }
}

/// Relative inflation of `V_M` in `eps`: the margin for the floating-point
/// evaluation of the control law and of the plan (`proofs/control_tracking.md`).
/// A tenth of it is the slack of the controller's checked decrease condition,
/// which must cover the width of the exact plan's enclosure at a point time
/// (up to about `10⁻¹¹` in `V`); the rest is room for the exact chain's jumps
/// at plan switches.
pub const LEVEL_INFLATION: f64 = 1e-6;

/// `V_ε = V_M (1 + LEVEL_INFLATION)`, rounded up: one expression for `eps`
/// and [`TrackingBounds::level_bound`].
fn inflated_level(v_m: f64) -> f64 {
    mul_up(v_m, 1.0 + LEVEL_INFLATION)
}

/// `ε`, `ε_p`, `ε_v` and the constants they rest on.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackingBounds {
    pub gains: Gains,
    pub sigma_m: f64,
    pub sigma_max: f64,
    /// `ε ≥ sqrt(2 V_M / σ_m)`: bound on `‖r‖`.
    pub eps: f64,
    /// `ε_p ≥ ε / K_r`: bound on every `|e_j|`.
    pub eps_p: f64,
    /// `ε_v ≥ 2ε`: bound on every `|ė_j|`.
    pub eps_v: f64,
    /// `α (ε (σ_M − σ_m) / 2 + (V_ε − V_M) / r_min)`, `r_min = √(2 V_M / σ_M)`:
    /// what the robust term may add beyond `‖ρ‖` while `V ≤ V_ε`
    /// ([`TrackingBounds::level_bound`]).
    pub robust_extra: f64,
}

impl TrackingBounds {
    /// # Errors
    /// `Domain` if a gain or eigenvalue bound is not positive and finite.
    pub fn new(gains: Gains, sigma_m: f64, sigma_max: f64) -> Result<Self> {
        for (name, x) in [("K_r", gains.k_r), ("V_M", gains.v_m), ("alpha", gains.alpha), ("sigma_m", sigma_m), ("sigma_M", sigma_max)] {
            if !(x.is_finite() && x > 0.0) {
                return Err(Error::domain(format!("{name} = {x} must be positive and finite")));
            }
        }
        if sigma_max < sigma_m {
            return Err(Error::domain(format!("sigma_M = {sigma_max} is below sigma_m = {sigma_m}")));
        }
        // ε = sqrt(2 V_M / σ_m), each step rounded up; dividing by a lower
        // bound of σ_m only increases it. V_M is inflated by
        // LEVEL_INFLATION: a tenth of it is the level the controller's
        // run-time check proves (the law evaluated in floating point, its
        // premises taken over enclosures of the exact plan), the rest is
        // room for the exact chain's jumps at plan switches (switch_room).
        let level = inflated_level(gains.v_m);
        let eps = sqrt_up(div_up(mul_up(2.0, level), sigma_m));
        let eps_p = div_up(eps, gains.k_r);
        let eps_v = mul_up(2.0, eps);
        let spread = (sigma_max - sigma_m).next_up();
        // Above V_M the law's V estimate exceeds V_M by at most
        // (V̂ − V) + (V − V_M), and it does so only where ‖r‖ > r_min.
        let r_min = sqrt_down(div_down(mul_down(2.0, gains.v_m), sigma_max));
        let above = div_up(sub_up(level, gains.v_m), r_min);
        let robust_extra = mul_up(gains.alpha, add_up(mul_up(eps, mul_up(0.5, spread)), above));
        Ok(TrackingBounds { gains, sigma_m, sigma_max, eps, eps_p, eps_v, robust_extra })
    }

    /// The bounds with the default gains and the model's certified `σ_m`,
    /// `σ_M` (embedded certificate, or computed when there is none).
    ///
    /// # Errors
    /// As `dynamics::eigen_bounds_cached`, `EigenBound::require_positive`
    /// and [`TrackingBounds::new`].
    pub fn certified(model: &crate::model::Model) -> Result<Self> {
        let (eig, _) = crate::dynamics::eigen_bounds_cached(model, None, &crate::dynamics::EigenBoundOptions::default())?;
        eig.require_positive(&model.source)?;
        Self::new(Gains::default(), eig.sigma_m, eig.sigma_max)
    }

    /// `V_ε = V_M (1 + LEVEL_INFLATION)`, rounded up: the level `eps` is
    /// computed from. `V` of the exact chain of plans stays below it: below
    /// [`TrackingBounds::checked_level`] between switches, plus the jumps at
    /// switches ([`TrackingBounds::level_after_switch`]).
    pub fn level_bound(&self) -> f64 {
        inflated_level(self.gains.v_m)
    }

    /// An upper bound of `V − V_L` (`V_L` the checked level) just after a
    /// plan switch at which the exact desired `q_d`, `q̇_d` jump by at most
    /// `dq`, `dqd` (2-norms), given `excess ≥ V − V_L` just before:
    /// `√V⁺ ≤ √V⁻ + √(σ_M/2) ‖δ_r‖` with `δ_r = δ_q̇ + K_r δ_q`, since
    /// `√(2V) = ‖r‖_M` is a norm and `M ⪯ σ_M I`. The decrease condition
    /// then pulls `V` back toward `V_L`; the bound ignores that decay.
    pub fn level_after_switch(&self, excess: f64, dq: f64, dqd: f64) -> f64 {
        let v_l = self.checked_level();
        let dr = add_up(dqd, mul_up(self.gains.k_r, dq));
        let root = add_up(sqrt_up(add_up(v_l, excess)), mul_up(sqrt_up(mul_up(0.5, self.sigma_max)), dr));
        sub_up(mul_up(root, root), v_l).max(0.0)
    }

    /// The room the exact chain's jumps at plan switches may use, as
    /// `(V room, position room)`: `V` may rise by half of `V_ε − V_L` above
    /// `V_L`, to `V_½`, and the position errors' jumps may add up to
    /// `(eps − √(2 V_½/σ_m)) / K_r` on each joint. Within both, `|e_j| ≤ eps_p`
    /// and `|ė_j| ≤ eps_v` still hold (`proofs/control_tracking.md`).
    pub fn switch_room(&self) -> (f64, f64) {
        let v_l = self.checked_level();
        let v_room = mul_down(0.5, sub_down(self.level_bound(), v_l)).max(0.0);
        let eps_half = sqrt_up(div_up(mul_up(2.0, add_up(v_l, v_room)), self.sigma_m));
        (v_room, div_down(sub_down(self.eps, eps_half), self.gains.k_r).max(0.0))
    }

    /// The level `V_M (1 + LEVEL_INFLATION/10)`, rounded down, below which
    /// the controller's run-time check keeps `V` (premise (H6) of
    /// `proofs/control_tracking.md`); `eps` rests on a level above it.
    pub fn checked_level(&self) -> f64 {
        mul_down(self.gains.v_m, 1.0 + 0.1 * LEVEL_INFLATION)
    }

    /// Bound on `|v_j|` (and `‖v‖`) of the robust input, given `ρ̄ ≥ ‖ρ‖`.
    pub fn robust_input_bound(&self, rho_norm: f64) -> f64 {
        add_up(rho_norm, self.robust_extra)
    }

    /// Bound on `|u_j − τ_nom,j|` of the applied input `fl(τ_nom) + v`,
    /// given `ρ̄ ≥ ‖ρ‖`: the robust term's bound plus the float nominal
    /// torque's distance from the exact one (which the controller checks
    /// against `ROUNDING_ALLOWANCE`), the allowance doubled to cover the
    /// rounding of `λ r/‖r‖` as well.
    pub fn applied_input_radius(&self, rho_norm: f64) -> f64 {
        add_up(self.robust_input_bound(rho_norm), mul_up(2.0, super::ROUNDING_ALLOWANCE))
    }

    /// Bound on `|q̈_j − q̈_d,j|` of the executed motion (MATH §5a):
    /// `K_r ε_v + (ρ̄ + v̄ + c̄ ε) / σ_m`, where `ρ̄ ≥ ‖w‖`, `v̄ ≥ ‖v‖` and
    /// `c̄ ≥ ‖C(q, q̇)‖₂` over the states considered.
    pub fn acceleration_deviation(&self, rho_norm: f64, c_norm: f64) -> f64 {
        let v = self.robust_input_bound(rho_norm);
        let rdot = div_up(add_up(add_up(rho_norm, v), mul_up(c_norm, self.eps)), self.sigma_m);
        add_up(mul_up(self.gains.k_r, self.eps_v), rdot)
    }
}
