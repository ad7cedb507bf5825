//! Plant and controller in separate processes over UDP (`flpec serve`, `flpec control`;
//! `docs/HIL.md`): the link's datagrams are [`flpec_link`]'s.
//!
//! - [`plant`]: the plant's side, [`serve`]: the built-in run loop with a controller that is
//!   the link ([`Mode::Lockstep`]: `flpec run` by construction; [`Mode::Realtime`]: paced by
//!   the monotonic clock, one sample of actuation delay, timing measured into
//!   [`HilSummary`], the summary's block, `crate::summary`, re-exported).
//! - [`client`]: the controller's side, [`control`]: any [`flpec_control::Controller`] answers
//!   the plant's samples.
//! - [`ActuationDelay`] (the run loop's, `crate::run`, re-exported): `[hil]
//!   actuation_delay_samples` for the built-in run loop, so that an offline run has the
//!   real-time plant's delay.
//! - [`clock`]: the thread's CPU clock, percentiles, `SCHED_FIFO`/`mlockall`, the
//!   sleep-then-spin wait.

pub mod client;
pub mod clock;
mod cycles;
pub mod plant;

pub use client::{connect, control, ControlEnd, ControlOptions, ControlReport};
pub use cycles::CommandCycles;
pub use plant::{bind, sample_count, serve, wait_for_hello, Mode, ServeOptions};

// Below hil, so that the run loop and the summary never import it (no circle).
pub use crate::run::{with_actuation_delay, ActuationDelay};
pub use crate::summary::HilSummary;

use crate::run::SimError;

/// Why a link could not be set up or used.
#[derive(Debug, thiserror::Error)]
pub enum HilError {
    /// An address that cannot be resolved or bound (bad input).
    #[error("{flag} {addr}: {reason}")]
    Address {
        /// `--bind` or `--plant`.
        flag: String,
        /// The address given.
        addr: String,
        /// Why not.
        reason: String,
    },
    /// No controller announced itself.
    #[error("no hello from a controller on {local} within {timeout_s} s")]
    NoHello {
        /// The plant's address.
        local: String,
        /// How long it waited \[s\].
        timeout_s: f64,
    },
    /// The plant sent nothing.
    #[error("no sample from the plant at {plant} within {timeout_s} s")]
    NoPlant {
        /// The plant's address.
        plant: String,
        /// How long it waited \[s\].
        timeout_s: f64,
    },
    /// SIGINT before the run started.
    #[error("interrupted (SIGINT)")]
    Interrupted,
    /// The socket failed.
    #[error("link: {0}")]
    Io(std::io::Error),
    /// The run could not start or write its outputs.
    #[error(transparent)]
    Sim(#[from] SimError),
}
