//! Layer 9: closed-loop simulation of the true system.

mod closed_loop;
mod executor;

pub use closed_loop::{chain_desired, rk4_step, simulate_chain, StepRecord};
pub use executor::{Monitor, Simulator};
