//! Indeterminates with a global identity, so that two polynomial zonotopes
//! that share one stay correlated when combined.
//!
//! An [`IndetId`] packs a kind (4 bits) and an index (28 bits); ids order by
//! kind first, so the trajectory parameters `k` come first in every layout.
//! Structured kinds (`k` of joint j, tracking errors of joint j, time of
//! interval i) are the same id wherever they are made, with no shared state;
//! anonymous ones (fresh generators, Taylor remainders) come from an
//! [`IndetRegistry`] that hands out new indices and remembers their labels.

use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum IndetKind {
    /// Trajectory parameter `k_j` of joint `j`.
    K = 0,
    /// Position tracking error of joint `j` (scaled by `ε_p`).
    TrackingPos = 1,
    /// Velocity tracking error of joint `j` (scaled by `ε_v`).
    TrackingVel = 2,
    /// Time within time interval `i`.
    Time = 3,
    /// Lagrange remainder of a Taylor enclosure.
    Taylor = 4,
    /// Uncertain model parameter.
    Param = 5,
    /// Any other fresh generator (e.g. from an interval).
    Fresh = 6,
    /// Deviation of the executed acceleration of joint `j` from the plan.
    TrackingAcc = 7,
}

const INDEX_BITS: u32 = 28;
const INDEX_MASK: u32 = (1 << INDEX_BITS) - 1;

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct IndetId(u32);

impl IndetId {
    /// # Panics
    /// If `index ≥ 2^28`.
    #[track_caller]
    pub fn new(kind: IndetKind, index: u32) -> Self {
        assert!(index <= INDEX_MASK, "indeterminate index {index} exceeds 2^28 - 1");
        IndetId(((kind as u32) << INDEX_BITS) | index)
    }

    pub fn k(joint: usize) -> Self {
        Self::new(IndetKind::K, joint as u32)
    }
    pub fn tracking_pos(joint: usize) -> Self {
        Self::new(IndetKind::TrackingPos, joint as u32)
    }
    pub fn tracking_vel(joint: usize) -> Self {
        Self::new(IndetKind::TrackingVel, joint as u32)
    }
    pub fn tracking_acc(joint: usize) -> Self {
        Self::new(IndetKind::TrackingAcc, joint as u32)
    }
    pub fn time(interval: usize) -> Self {
        Self::new(IndetKind::Time, interval as u32)
    }

    pub fn kind(self) -> IndetKind {
        match self.0 >> INDEX_BITS {
            0 => IndetKind::K,
            1 => IndetKind::TrackingPos,
            2 => IndetKind::TrackingVel,
            3 => IndetKind::Time,
            4 => IndetKind::Taylor,
            5 => IndetKind::Param,
            6 => IndetKind::Fresh,
            _ => IndetKind::TrackingAcc,
        }
    }

    pub fn index(self) -> u32 {
        self.0 & INDEX_MASK
    }

    pub fn is_k(self) -> bool {
        self.kind() == IndetKind::K
    }

    pub fn raw(self) -> u32 {
        self.0
    }
}

impl fmt::Debug for IndetId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}#{}", self.kind(), self.index())
    }
}

/// Hands out anonymous indeterminates and remembers what each stands for.
///
/// One registry per planning iteration (or per thread); ids from two
/// registries must not be mixed in one computation.
#[derive(Clone, Debug, Default)]
pub struct IndetRegistry {
    next: [u32; 8],
    labels: Vec<(IndetId, String)>,
}

impl IndetRegistry {
    pub fn new() -> Self {
        Self::default()
    }

    /// A new indeterminate of `kind` (`Taylor`, `Param` or `Fresh`; the
    /// structured kinds have fixed ids and should be made with their constructors).
    pub fn fresh(&mut self, kind: IndetKind, label: impl Into<String>) -> IndetId {
        let slot = &mut self.next[kind as usize];
        let id = IndetId::new(kind, *slot);
        *slot += 1;
        self.labels.push((id, label.into()));
        id
    }

    pub fn label(&self, id: IndetId) -> Option<&str> {
        self.labels.iter().find(|(i, _)| *i == id).map(|(_, l)| l.as_str())
    }

    pub fn len(&self) -> usize {
        self.labels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }
}
