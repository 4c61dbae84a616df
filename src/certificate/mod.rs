//! Layer 8: what a planning iteration proves, its JSON form, and (in
//! `verify`) the independent verifier. The verifier imports only `interval`,
//! `model`, `dynamics`, `trajectory` and `control`, never the set code.

mod format;
pub mod verify;

pub use format::{Bound, BoxObstacle, Certificate, ContactRecord, IntervalBounds, SolverRecord, StartState, Timings, TrackingRecord, FAMILIES, FORMAT};
pub use verify::{CertificateReport, FamilyReport, Verdict, Verifier, VerifyOptions, ErrorBalls};
