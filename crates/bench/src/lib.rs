//! The benchmark beyond the paper.
pub mod course;
pub mod generate;
pub mod shortest;
