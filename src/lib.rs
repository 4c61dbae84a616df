//! `waitr`: certified real-time motion planning for robot arms that carry
//! unsecured objects, built on sound interval and polynomial-zonotope arithmetic.
//!
//! Layers (see `ARCHITECTURE.md`): `interval` → `pz` → … Each module may import
//! only modules of its own layer or below.

pub mod error;
pub mod interval;
pub mod pz;
pub mod spatial;
pub mod model;
pub mod dynamics;
pub mod trajectory;
pub mod control;
pub mod reach;
pub mod constraints;
pub mod certificate;
pub mod planner;
pub mod sim;
pub mod experiment;
pub mod report;
pub mod soundness;
pub mod cli;
#[cfg(test)]
mod test_rng;

pub use error::{Error, ErrorKind, Result};
