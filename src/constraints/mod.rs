//! Layer 7: constraints on the trajectory parameter `k`, built from the
//! reachable sets; each evaluates cheaply (value and gradient) for the
//! optimiser and soundly (interval arithmetic) for the certificate.

pub mod basis;
pub mod collision;
pub mod contact;
pub mod limits;
mod word_hash;

pub use basis::{BasisBuilder, BasisPolys, BasisPolysList, MonomialBasis, UninternedPolys};
pub use collision::{any_obstacle_overlapping, obstacles_overlapping, BoxObstacle, CollisionConstraint, CollisionGroup, CollisionSet, FacetWindow, MaxWork, SharedCentre};
pub use contact::{k_factors, k_factors_into, Component, ContactConstraint, ContactKind, ContactValues, KPoly, KPolys, PowTable, FOLD_BELOW};
pub use limits::{limit_constraints, LimitConstraint, LimitKind};
