//! The MAVLink bridge (work in progress).
