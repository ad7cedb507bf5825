//! The status codes and their messages. `0` is success; every other code names one thing that
//! is wrong. A refused setting has a code of its own per controller and key:
//! `FLPEC_ERR_RANGE_ITERATIVE` or `FLPEC_ERR_RANGE_ON_DEMAND` plus the key's position in
//! the controller's list of keys (`flpec_control::ControllerKind::keys`), so that its message,
//! though static, names the key and its allowed range.

use core::ffi::{c_int, CStr};

use flpec_control::{ConfigError, ControllerKind, SetError};

/// Success.
pub const FLPEC_OK: c_int = 0;
/// A pointer argument is NULL.
pub const FLPEC_ERR_NULL: c_int = 1;
/// The controller pointer is misaligned or points to something `flpec_controller_init` did
/// not make.
pub const FLPEC_ERR_NOT_A_CONTROLLER: c_int = 2;
/// The key is not valid UTF-8.
pub const FLPEC_ERR_KEY_NOT_UTF8: c_int = 3;
/// The key is not a setting of the iterative controller.
pub const FLPEC_ERR_UNKNOWN_KEY_ITERATIVE: c_int = 4;
/// The key is not a setting of the on-demand controller.
pub const FLPEC_ERR_UNKNOWN_KEY_ON_DEMAND: c_int = 5;
/// `flpec_controller_set` after the first sample.
pub const FLPEC_ERR_SET_AFTER_START: c_int = 6;
/// First of the iterative controller's out-of-range codes: `+ i` for its key number `i`
/// (docs/C-API.md lists them).
pub const FLPEC_ERR_RANGE_ITERATIVE: c_int = 100;
/// First of the on-demand controller's out-of-range codes: `+ i` for its key number `i`.
pub const FLPEC_ERR_RANGE_ON_DEMAND: c_int = 200;

/// The first code after the block that starts at `base` (room for 100 keys per controller).
const RANGE_BLOCK: c_int = 100;

/// `text` (ending in its NUL) as a C string; checked when compiled (a `const` panic is a
/// compile error, never a run-time one).
const fn cstr(text: &'static str) -> &'static CStr {
    match CStr::from_bytes_with_nul(text.as_bytes()) {
        Ok(c) => c,
        Err(_) => panic!("a C string ends in its only NUL"),
    }
}

/// The message of a code that is none of these.
pub(crate) const UNKNOWN_STATUS: &CStr =
    cstr("unknown status code (not one flpec_control returns)\0");

// Each message a constant, so that `cstr` runs when compiled.
const MESSAGE_OK: &CStr = cstr("ok\0");
const MESSAGE_ERR_KEY_NOT_UTF8: &CStr =
    cstr("the key is not valid UTF-8 (keys are ASCII names such as \"small_gain_s_per_pa\")\0");
const MESSAGE_ERR_NULL: &CStr = cstr("a pointer argument is NULL\0");
const MESSAGE_ERR_NOT_A_CONTROLLER: &CStr = cstr("the controller pointer is misaligned or points to storage that flpec_controller_init did not initialise\0");
const MESSAGE_ERR_UNKNOWN_KEY_ITERATIVE: &CStr = cstr("not a setting of the iterative controller; its settings: sample_period_s, atmosphere_pressure_pa, supply_pressure_pa, initial_injection_s, small_gain_s_per_pa, large_gain_s_per_pa, injection_min_s, injection_max_s, exhaust_duration_s, detection_hysteresis_pa, timeout_s, no_pump_arming_pa, rest_duration_s, supply_pressure_source\0");
const MESSAGE_ERR_UNKNOWN_KEY_ON_DEMAND: &CStr = cstr("not a setting of the on-demand controller; its settings: sample_period_s, atmosphere_pressure_pa, set_point_pa, band_pa, reservoir_sensor_hold_s, initial_injection_s, injection_min_s, injection_max_s, pumping_margin_pa, margin_gain_s_per_pa, injection_step_max_s, exhaust_duration_s, detection_hysteresis_pa, timeout_s, no_pump_arming_pa, rest_duration_s, misfire_window_s, ignition_rise_pa, max_resparks\0");
const MESSAGE_ERR_SET_AFTER_START: &CStr = cstr("flpec_controller_set after the first sample: the settings are fixed once the controller runs (initialise the storage again to start afresh)\0");

/// The message of `status`.
pub fn status_message(status: c_int) -> &'static CStr {
    match status {
        FLPEC_OK => MESSAGE_OK,
        FLPEC_ERR_NULL => MESSAGE_ERR_NULL,
        FLPEC_ERR_NOT_A_CONTROLLER => MESSAGE_ERR_NOT_A_CONTROLLER,
        FLPEC_ERR_KEY_NOT_UTF8 => MESSAGE_ERR_KEY_NOT_UTF8,
        FLPEC_ERR_UNKNOWN_KEY_ITERATIVE => MESSAGE_ERR_UNKNOWN_KEY_ITERATIVE,
        FLPEC_ERR_UNKNOWN_KEY_ON_DEMAND => MESSAGE_ERR_UNKNOWN_KEY_ON_DEMAND,
        FLPEC_ERR_SET_AFTER_START => MESSAGE_ERR_SET_AFTER_START,
        _ => range_message(status).unwrap_or(UNKNOWN_STATUS),
    }
}

/// The message of an out-of-range code, from the key table of `flpec_control`.
fn range_message(status: c_int) -> Option<&'static CStr> {
    let (kind, base) = if (FLPEC_ERR_RANGE_ITERATIVE..FLPEC_ERR_RANGE_ITERATIVE + RANGE_BLOCK)
        .contains(&status)
    {
        (ControllerKind::Iterative, FLPEC_ERR_RANGE_ITERATIVE)
    } else if (FLPEC_ERR_RANGE_ON_DEMAND..FLPEC_ERR_RANGE_ON_DEMAND + RANGE_BLOCK).contains(&status)
    {
        (ControllerKind::OnDemand, FLPEC_ERR_RANGE_ON_DEMAND)
    } else {
        return None;
    };
    let index = usize::try_from(status - base).ok()?;
    let key = kind.keys().get(index)?;
    CStr::from_bytes_with_nul(key.message_nul.as_bytes()).ok()
}

fn range_base(kind: ControllerKind) -> c_int {
    match kind {
        ControllerKind::Iterative => FLPEC_ERR_RANGE_ITERATIVE,
        ControllerKind::OnDemand => FLPEC_ERR_RANGE_ON_DEMAND,
    }
}

/// The code of a key number (`index` is below 100: the tables hold under 20 keys).
fn range_code(kind: ControllerKind, index: usize) -> c_int {
    range_base(kind) + c_int::try_from(index).unwrap_or(RANGE_BLOCK - 1)
}

/// The status of a refused setting: the key's own out-of-range code (its message gives every
/// constraint on it, those with the settings it bounds included).
pub(crate) fn status_of_set_error(e: &SetError) -> c_int {
    match *e {
        SetError::UnknownKey {
            kind: ControllerKind::Iterative,
        } => FLPEC_ERR_UNKNOWN_KEY_ITERATIVE,
        SetError::UnknownKey {
            kind: ControllerKind::OnDemand,
        } => FLPEC_ERR_UNKNOWN_KEY_ON_DEMAND,
        SetError::OutOfRange { kind, index, .. } => range_code(kind, index),
    }
}

/// The status of settings that do not validate: the out-of-range code of the field named.
pub(crate) fn status_of_config_error(kind: ControllerKind, e: &ConfigError) -> c_int {
    match kind.key(e.field) {
        Some((index, _)) => range_code(kind, index),
        None => FLPEC_ERR_NOT_A_CONTROLLER,
    }
}
