//! The controller in this image (the `iterative` or the `on-demand` feature), built from its
//! defaults and the `KEY=VALUE` settings of the command line.

use flpec_control::{Commands, Sample};

#[cfg(all(feature = "iterative", feature = "on-demand"))]
compile_error!("build one controller per image: the `iterative` or the `on-demand` feature");
#[cfg(not(any(feature = "iterative", feature = "on-demand")))]
compile_error!("choose the controller: --features iterative, or --features on-demand");

/// At most this many settings on the command line.
pub const MAX_SETTINGS: usize = 32;

/// Why the controller could not be built.
#[derive(Clone, Copy, Debug)]
pub enum SetupError {
    /// A setting was refused: the key and why (with the allowed range).
    Setting(&'static str, &'static str),
    /// The settings together are invalid.
    Config(&'static str),
}

#[cfg(feature = "iterative")]
mod active {
    use super::SetupError;
    use flpec_control::{Config, IterativeController};

    /// The controller of this image.
    pub type Active = IterativeController;
    /// Its name, as the scenario's `[controller] type` spells it.
    pub const NAME: &str = "iterative";

    pub fn build(settings: &[(&str, f64)]) -> Result<Active, SetupError> {
        // closed-loop's hysteresis: 3 x the filtered noise of its pump sensor (2 kPa, 1 kHz).
        let config = Config {
            detection_hysteresis_pa: f64::from_bits(0x40a5_b285_56a2_88ec), // 2777.2604265968457
            ..Config::default()
        };
        if let Some(&(_, _)) = settings.first() {
            return Err(SetupError::Setting("?", "settings are not supported yet"));
        }
        IterativeController::new(config).map_err(|_| SetupError::Config("invalid"))
    }
}

#[cfg(feature = "on-demand")]
mod active {
    use super::SetupError;
    use flpec_control::{PulsePauseConfig, PulsePauseController};

    /// The controller of this image.
    pub type Active = PulsePauseController;
    /// Its name, as the scenario's `[controller] type` spells it.
    pub const NAME: &str = "on-demand";

    pub fn build(settings: &[(&str, f64)]) -> Result<Active, SetupError> {
        let config = PulsePauseConfig {
            band_pa: 20_000.0,
            detection_hysteresis_pa: f64::from_bits(0x40a5_b285_56a2_88ec), // 2777.2604265968457
            ..PulsePauseConfig::default()
        };
        if let Some(&(_, _)) = settings.first() {
            return Err(SetupError::Setting("?", "settings are not supported yet"));
        }
        PulsePauseController::new(config).map_err(|_| SetupError::Config("invalid"))
    }
}

pub use active::{build, Active, NAME};

/// One sample step, as the host's replay does it: the commands, and any completed cycle's
/// record taken (records are not part of the command stream).
#[inline(always)]
pub fn step(controller: &mut Active, sample: &Sample) -> Commands {
    let commands = controller.on_sample(sample).commands;
    while controller.take_completed_cycle().is_some() {}
    commands
}
