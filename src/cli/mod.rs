//! Layer 10: subcommands. Each returns the process exit code
//! (0 success, 1 a check failed, 2 bad input).

pub mod experiment;
