//! The defaults a controller starts with: those the built-in scenarios give it (`closed-loop`
//! for the iterative controller, `air-supply` for the on-demand one), so that a C program and
//! `flpec replay` without `--set` run the same controller: [`Settings::built_in`], shared with
//! the firmware. The test `tests/defaults.rs` checks them against the scenarios field for
//! field.

use flpec_control::{ControllerKind, Settings};

/// The settings of `kind` in its built-in scenario ([`Settings::built_in`]).
pub fn default_settings(kind: ControllerKind) -> Settings {
    Settings::built_in(kind)
}
