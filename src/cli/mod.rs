//! Layer 10: subcommands. Each returns the process exit code
//! (0 success, 1 a check failed, 2 bad input with one line `error: …`).

pub mod args;
pub mod bench;
pub mod certify_model;
pub mod dynamics;
pub mod experiment;
pub mod model_show;
pub mod plan;
pub mod reach;
pub mod soundness;
pub mod world;
pub mod verify;
