//! Layer 9: closed-loop simulation of the true system.

mod closed_loop;
mod executor;
pub mod monitor;
pub mod true_params;

pub use closed_loop::{chain_desired, integrate_step, simulate_chain, ExactChain, Integrator, StepRecord};
pub use executor::{Monitor, Simulator};
pub use monitor::{check_state, true_contact_wrench, ViolationKind};
pub use true_params::{sample_true_system, TrueParameters, TrueSystem};
