//! Mass flow through restrictions: the compressible orifice law (7)-(10) with the laminar
//! regularisation of MODEL.md 7, and the one-way devices built on it.
//!
//! Sign convention: a one-way flow is `>= 0` from its upstream to its downstream port; a
//! two-way flow is positive from port `a` to port `b`.

mod orifice;

pub use orifice::{CheckValve, FlowLaw};
