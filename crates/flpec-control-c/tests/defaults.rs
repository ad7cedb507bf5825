//! The C interface's defaults are the built-in scenarios' settings, bit for bit.

use flpec_control::ControllerKind;
use flpec_control_c::default_settings;
use flpec_sim::scenario::Scenario;

#[test]
fn defaults_are_the_built_in_scenarios() {
    for (kind, name) in [
        (ControllerKind::Iterative, "closed-loop"),
        (ControllerKind::OnDemand, "air-supply"),
    ] {
        let scenario = Scenario::load(name, &[]).unwrap();
        let expected = scenario.controller_settings(kind);
        let got = default_settings(kind);
        // Debug prints every field in full (shortest round trip), so equal text is equal bits.
        assert_eq!(format!("{got:?}"), format!("{expected:?}"), "{name}");
        assert_eq!(got, expected, "{name}");
    }
}
