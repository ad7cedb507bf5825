//! flpec-ode: integrators for hybrid systems (placeholder; see issue 2).
#![warn(missing_docs)]

mod system;
pub use system::{Direction, NonPhysical, System};
