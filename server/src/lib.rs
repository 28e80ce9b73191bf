//! Spark-RS server: SimSpark's agent protocol over a world stepped with ODE's equations (spark-physics).
//!
//! The crate is split along the seam in `DESIGN.md`: [`world`] is the physics (no I/O).

pub mod app;
pub mod bench;
pub mod child;
pub mod config;
pub mod cpu_wake;
pub mod fidelity;
pub mod game;
pub mod monitor;
pub mod net;
pub mod record;
pub mod replay;
pub mod sim;
pub mod snapshot;
pub mod warnings;
pub mod world;
