//! The defaults a controller starts with: those the built-in scenarios give it (`closed-loop`
//! for the iterative controller, `air-supply` for the on-demand one), so that a C program and
//! `flpec replay` without `--set` run the same controller. Written out here because the
//! scenarios are TOML read by `flpec-sim`, which a microcontroller does not carry; the test
//! `tests/defaults.rs` checks them against the scenarios field for field.

use flpec_control::{Config, ControllerKind, PulsePauseConfig, Settings, SupplyPressureSource};

/// The detection hysteresis both scenarios derive \[Pa\]: 3 x the standard deviation of their
/// `P_p` sensor noise (2000 Pa white, 1 kHz second-order Butterworth, sampled at 10 kHz) after
/// the filter, 2777.26 Pa (`flpec_sim::sensors::filtered_noise_std_pa`). As bits, since
/// it is computed, not typed.
const SCENARIO_HYSTERESIS_PA: f64 = f64::from_bits(0x40A5_B285_56A2_88EC);

/// The settings of `kind` in its built-in scenario.
pub fn default_settings(kind: ControllerKind) -> Settings {
    match kind {
        // closed-loop: the crate's defaults but for the derived hysteresis; an infinite supply
        // at supply.pressure_pa = 653 kPa, so P_s is the fixed value.
        ControllerKind::Iterative => Settings::Iterative {
            config: Config {
                detection_hysteresis_pa: SCENARIO_HYSTERESIS_PA,
                ..Config::default()
            },
            supply_pressure_source: SupplyPressureSource::Fixed,
        },
        // air-supply: set_point_pa = 620 kPa, band_pa = 20 kPa, the derived hysteresis.
        ControllerKind::OnDemand => Settings::OnDemand(PulsePauseConfig {
            set_point_pa: 620_000.0,
            band_pa: 20_000.0,
            detection_hysteresis_pa: SCENARIO_HYSTERESIS_PA,
            ..PulsePauseConfig::default()
        }),
    }
}
