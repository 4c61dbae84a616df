//! The straight-line high-level planner: a fixed step along the straight line
//! to the goal in joint space.

use super::HighLevelPlanner;
use crate::model::Model;

/// Waypoint `q + min(1, step / ‖goal − q‖∞) (goal − q)`, with continuous
/// joints taking the short way round.
///
/// Default step `η = π/72`, the largest motion of one plan per joint: the
/// plan's position at `t_p = t_f/2` can advance at most `c(1/2) η = η/2`
/// from rest and about `0.8 η` in steady motion, so a waypoint one `η`
/// ahead is never inside the reach of a single plan (the optimiser is never
/// asked to slow down before the goal), yet close enough that clamping
/// `k ∈ [−1, 1]` per joint bends the direction of motion only a little.
#[derive(Clone, Debug)]
pub struct StraightLine {
    pub step: f64,
    /// `true` per joint without position limit (wrapped differences).
    pub continuous: Vec<bool>,
}

impl StraightLine {
    pub const DEFAULT_STEP: f64 = std::f64::consts::PI / 72.0;

    pub fn new(model: &Model, step: f64) -> Self {
        StraightLine { step, continuous: model.joints.iter().map(|j| j.position_limit.is_none()).collect() }
    }

    pub fn with_default_step(model: &Model) -> Self {
        Self::new(model, Self::DEFAULT_STEP)
    }

    /// The waypoint (a pure function of `q` and `goal`).
    ///
    /// # Panics
    /// If the lengths of `q`, `goal` and the joint list differ.
    #[track_caller]
    pub fn step_toward(&self, q: &[f64], goal: &[f64]) -> Vec<f64> {
        assert!(q.len() == goal.len() && q.len() == self.continuous.len(), "StraightLine: one value per joint");
        let d: Vec<f64> = q.iter().zip(goal).zip(&self.continuous).map(|((a, b), &c)| if c { super::wrap_angle(b - a) } else { b - a }).collect();
        let norm = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let s = if norm > self.step { self.step / norm } else { 1.0 };
        q.iter().zip(&d).map(|(a, x)| a + s * x).collect()
    }
}

impl HighLevelPlanner for StraightLine {
    fn waypoint(&mut self, q_current: &[f64], goal: &[f64]) -> Vec<f64> {
        self.step_toward(q_current, goal)
    }

    fn name(&self) -> &'static str {
        "straight_line"
    }
}
