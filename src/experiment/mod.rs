//! Layer 9: experiments — random worlds (trials, outcome counting and
//! sharding come with the experiment runner).

pub mod world;

pub use world::{random_world, World, WorldSettings, WORLD_FORMAT};
