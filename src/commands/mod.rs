//! The subcommands that talk MAVLink, each with its clap arguments.

pub mod fly;
pub mod sim;
