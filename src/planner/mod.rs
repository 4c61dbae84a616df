//! Layer 8: planning.

pub mod hlp;
