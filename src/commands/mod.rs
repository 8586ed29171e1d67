//! The subcommands with clap arguments of their own.

pub mod bench;
pub mod fly;
pub mod sim;
pub mod world;
