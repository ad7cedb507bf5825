//! docs/C-API.md lists every out-of-range status code with its key and allowed range, as the
//! library has them.

use flpec_control::ControllerKind;
use flpec_control_c::{FLPEC_ERR_RANGE_ITERATIVE, FLPEC_ERR_RANGE_ON_DEMAND};

#[test]
fn the_manual_lists_every_key_with_its_code_and_range() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/C-API.md");
    let manual = std::fs::read_to_string(path).unwrap();
    for (kind, base) in [
        (ControllerKind::Iterative, FLPEC_ERR_RANGE_ITERATIVE),
        (ControllerKind::OnDemand, FLPEC_ERR_RANGE_ON_DEMAND),
    ] {
        for (i, key) in kind.keys().iter().enumerate() {
            let row = format!("| {} | `{}` | {} |", base + i as i32, key.name, key.allowed);
            assert!(manual.contains(&row), "docs/C-API.md lacks the row\n{row}");
        }
    }
}
