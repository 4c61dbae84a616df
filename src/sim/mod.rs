//! Layer 9: closed-loop simulation of the true system.

mod closed_loop;

pub use closed_loop::{chain_desired, simulate_chain, StepRecord};
