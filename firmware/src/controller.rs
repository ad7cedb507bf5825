//! The controller the image steps: chosen by name at run time and set up through
//! `flpec-control`'s by-name settings ([`Settings`], [`AnyController`]), the API the C
//! interface wraps, starting from the settings of the built-in scenario `flpec replay` uses for
//! that controller.

use flpec_control::{
    AnyController, Commands, Controller, ControllerKind, Sample, SetError, Settings,
    SupplyPressureSource,
};

/// At most this many settings on the command line.
pub const MAX_SETTINGS: usize = 32;

/// The settings the built-in scenario gives `kind` ([`Settings::built_in`]: `closed-loop`
/// for the iterative controller, `air-supply` for the on-demand one), as `flpec replay` and the
/// C interface start from. CI (`.ci/firmware.sh`) also compares the image with `flpec replay`
/// on recorded streams.
pub fn defaults(kind: ControllerKind) -> Settings {
    Settings::built_in(kind)
}

/// The controller named `name` (`iterative`, `on-demand`).
pub fn kind(name: &str) -> Option<ControllerKind> {
    [ControllerKind::Iterative, ControllerKind::OnDemand]
        .into_iter()
        .find(|k| k.as_str() == name)
}

/// Why the controller could not be built.
#[derive(Clone, Copy, Debug)]
pub enum SetupError<'a> {
    /// `KEY=VALUE` with a VALUE that is not a number.
    NotANumber(&'a str, &'a str),
    /// The setter refused `KEY`.
    Refused(&'a str, SetError),
    /// Settings that do not validate together (cannot happen through the setter).
    Invalid,
}

/// The controller `kind` with its scenario's settings, then each `(KEY, VALUE)` in order
/// through [`Settings::set`]; `supply_pressure_source` also takes `fixed` and `sensor`, as
/// `flpec replay --set` does.
pub fn build<'a>(
    kind: ControllerKind,
    settings: &[(&'a str, &'a str)],
) -> Result<AnyController, SetupError<'a>> {
    let mut s = defaults(kind);
    for &(key, text) in settings {
        let text = text.trim();
        let value = match (key, SupplyPressureSource::from_name(text)) {
            ("supply_pressure_source", Some(source)) => {
                f64::from(u8::from(source == SupplyPressureSource::Sensor))
            }
            _ => text
                .parse::<f64>()
                .map_err(|_| SetupError::NotANumber(key, text))?,
        };
        s.set(key, value).map_err(|e| SetupError::Refused(key, e))?;
    }
    s.controller().map_err(|_| SetupError::Invalid)
}

/// One sample step, as the host's replay does it: the commands, and any completed cycle's
/// record taken (records are not part of the command stream).
#[inline(always)]
pub fn step(controller: &mut AnyController, sample: &Sample) -> Commands {
    let commands = controller.on_sample(sample).commands;
    while controller.take_completed_cycle().is_some() {}
    commands
}
