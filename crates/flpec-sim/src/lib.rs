//! flpec-sim: scenarios, the run loop, sensors and recorders (placeholder; see issue 5).
#![warn(missing_docs)]

pub mod plots;
