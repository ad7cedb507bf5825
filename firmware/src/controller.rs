//! The controller the image steps: chosen by name at run time and set up through
//! `flpec-control`'s by-name settings ([`Settings`], [`AnyController`]), the API the C
//! interface wraps, starting from the settings of the built-in scenario `flpec replay` uses for
//! that controller.

use flpec_control::{
    AnyController, Commands, Config, Controller, ControllerKind, PulsePauseConfig, Sample,
    SetError, Settings, SupplyPressureSource,
};

/// At most this many settings on the command line.
pub const MAX_SETTINGS: usize = 32;

/// The detection hysteresis the built-in scenarios derive \[Pa\]: 3 x the standard deviation
/// of their pump sensor's noise (2000 Pa white, 1 kHz second-order Butterworth, 10 kHz) after
/// the filter, 2777.2604265968457 Pa, as bits since it is computed on the host. CI
/// (`.ci/firmware.sh`) compares the image with `flpec replay` on recorded streams, which fails
/// if these defaults drift from the scenarios.
const SCENARIO_HYSTERESIS_PA: f64 = f64::from_bits(0x40A5_B285_56A2_88EC);

/// The settings the built-in scenario gives `kind`: `closed-loop` for the iterative controller
/// (the crate's defaults but for the derived hysteresis; a fixed supply at 653 kPa), and
/// `air-supply` for the on-demand one (band 20 kPa around 620 kPa, the derived hysteresis).
pub fn defaults(kind: ControllerKind) -> Settings {
    match kind {
        ControllerKind::Iterative => Settings::Iterative {
            config: Config {
                detection_hysteresis_pa: SCENARIO_HYSTERESIS_PA,
                ..Config::default()
            },
            supply_pressure_source: SupplyPressureSource::Fixed,
        },
        ControllerKind::OnDemand => Settings::OnDemand(PulsePauseConfig {
            set_point_pa: 620_000.0,
            band_pa: 20_000.0,
            detection_hysteresis_pa: SCENARIO_HYSTERESIS_PA,
            ..PulsePauseConfig::default()
        }),
    }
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
