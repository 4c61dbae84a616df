//! Layer 8: what a planning iteration proves, its JSON form, and (in
//! `verify`) the independent verifier. The verifier imports only `interval`,
//! `model`, `dynamics`, `trajectory` and `control`, never the set code.

mod format;

pub use format::{Bound, Certificate, ContactRecord, IntervalBounds, SolverRecord, StartState, Timings, TrackingRecord, FAMILIES, FORMAT};
