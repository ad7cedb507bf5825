//! The C interface called from Rust as C would call it: every invalid argument gives its
//! status, every status its message, and the controller it steps is the Rust one.

use std::ffi::{c_char, c_void, CStr, CString};
use std::mem::MaybeUninit;

use flpec_control::{Controller, ControllerKind, Sample};
use flpec_control_c::*;

const ITERATIVE: flpec_controller_kind = flpec_controller_kind::FLPEC_CONTROLLER_ITERATIVE;
const ON_DEMAND: flpec_controller_kind = flpec_controller_kind::FLPEC_CONTROLLER_ON_DEMAND;

/// Storage as a C program would declare it: aligned well beyond what is needed.
#[repr(C, align(64))]
struct Storage([u8; 4096]);

fn storage() -> Box<Storage> {
    assert!(flpec_controller_size() <= 4096);
    assert!(flpec_controller_align() <= 64);
    Box::new(Storage([0xA5; 4096]))
}

fn init(s: &mut Storage, kind: flpec_controller_kind) -> *mut flpec_controller {
    let c = unsafe { flpec_controller_init(s.0.as_mut_ptr().cast(), s.0.len(), kind.into()) };
    assert!(!c.is_null());
    c
}

fn message(status: i32) -> String {
    let p = flpec_status_message(status);
    assert!(!p.is_null());
    unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string()
}

fn set(c: *mut flpec_controller, key: &str, value: f64) -> i32 {
    let key = CString::new(key).unwrap();
    unsafe { flpec_controller_set(c, key.as_ptr(), value) }
}

fn step(c: *mut flpec_controller, s: &flpec_sample) -> (i32, flpec_commands) {
    let mut out = flpec_commands {
        injector_open: 7,
        exhaust_open: 7,
        spark: 7,
    };
    let status = unsafe { flpec_controller_on_sample(c, s, &mut out) };
    (status, out)
}

const REST: flpec_sample = flpec_sample {
    t_s: 0.0,
    pc_pa: 101_325.0,
    pe_pa: 101_325.0,
    pp_pa: 101_325.0,
    ps_pa: f64::NAN,
};

#[test]
fn init_refuses_null_short_misaligned_storage_and_unknown_kinds() {
    let mut s = storage();
    let size = flpec_controller_size();
    let align = flpec_controller_align();
    assert!(align >= 8, "holds f64s: {align}");
    let p: *mut c_void = s.0.as_mut_ptr().cast();
    unsafe {
        assert!(flpec_controller_init(std::ptr::null_mut(), 4096, ITERATIVE.into()).is_null());
        assert!(flpec_controller_init(p, size - 1, ITERATIVE.into()).is_null());
        assert!(flpec_controller_init(p, 0, ON_DEMAND.into()).is_null());
        let misaligned = s.0.as_mut_ptr().add(1).cast();
        assert!(flpec_controller_init(misaligned, 4000, ITERATIVE.into()).is_null());
        let half = s.0.as_mut_ptr().add(align / 2).cast();
        assert!(flpec_controller_init(half, 4000, ITERATIVE.into()).is_null());
        for bad in [2, 3, u32::MAX] {
            assert!(
                flpec_controller_init(p, 4096, KindArg(bad)).is_null(),
                "{bad}"
            );
        }
        // Exactly the size, aligned: accepted; the controller is at the storage's start.
        let c = flpec_controller_init(p, size, ITERATIVE.into());
        assert_eq!(c.cast::<c_void>(), p);
    }
}

#[test]
fn null_and_foreign_pointers_are_statuses() {
    let mut s = storage();
    let c = init(&mut s, ITERATIVE);
    let mut out = flpec_commands::default();
    let key = c"timeout_s";
    unsafe {
        assert_eq!(
            flpec_controller_set(std::ptr::null_mut(), key.as_ptr(), 0.05),
            FLPEC_ERR_NULL
        );
        assert_eq!(
            flpec_controller_set(c, std::ptr::null(), 0.05),
            FLPEC_ERR_NULL
        );
        assert_eq!(
            flpec_controller_on_sample(std::ptr::null_mut(), &REST, &mut out),
            FLPEC_ERR_NULL
        );
        assert_eq!(
            flpec_controller_on_sample(c, std::ptr::null(), &mut out),
            FLPEC_ERR_NULL
        );
        assert_eq!(
            flpec_controller_on_sample(c, &REST, std::ptr::null_mut()),
            FLPEC_ERR_NULL
        );
        // Storage never initialised, and a misaligned pointer into a real controller.
        let mut raw = storage();
        let foreign: *mut flpec_controller = raw.0.as_mut_ptr().cast();
        assert_eq!(
            flpec_controller_on_sample(foreign, &REST, &mut out),
            FLPEC_ERR_NOT_A_CONTROLLER
        );
        assert_eq!(
            flpec_controller_set(foreign, key.as_ptr(), 0.05),
            FLPEC_ERR_NOT_A_CONTROLLER
        );
        let misaligned = c.cast::<u8>().add(1).cast();
        assert_eq!(
            flpec_controller_on_sample(misaligned, &REST, &mut out),
            FLPEC_ERR_NOT_A_CONTROLLER
        );
        // None of these stepped the controller: its first step is still the start-up.
        assert_eq!(out, flpec_commands::default());
    }
    let (status, out) = step(c, &REST);
    assert_eq!(status, FLPEC_OK);
    assert_eq!(out.injector_open, 1);
}

#[test]
fn keys_that_are_not_settings_or_not_utf8() {
    let mut s = storage();
    let c = init(&mut s, ITERATIVE);
    assert_eq!(set(c, "band_pa", 1e4), FLPEC_ERR_UNKNOWN_KEY_ITERATIVE);
    assert_eq!(set(c, "", 1.0), FLPEC_ERR_UNKNOWN_KEY_ITERATIVE);
    assert_eq!(
        set(c, "controller.timeout_s", 0.05),
        FLPEC_ERR_UNKNOWN_KEY_ITERATIVE
    );
    let bad = [0xff_u8 as c_char, b'a' as c_char, 0];
    assert_eq!(
        unsafe { flpec_controller_set(c, bad.as_ptr(), 1.0) },
        FLPEC_ERR_KEY_NOT_UTF8
    );
    let mut s2 = storage();
    let d = init(&mut s2, ON_DEMAND);
    assert_eq!(
        set(d, "small_gain_s_per_pa", 1e-8),
        FLPEC_ERR_UNKNOWN_KEY_ON_DEMAND
    );
    assert_eq!(set(d, "band_pa", 1e4), FLPEC_OK);
}

#[test]
fn out_of_range_values_name_the_key_and_its_range() {
    let mut s = storage();
    let c = init(&mut s, ITERATIVE);
    let status = set(c, "small_gain_s_per_pa", 1.0);
    assert_eq!(status, FLPEC_ERR_RANGE_ITERATIVE + 4);
    assert_eq!(
        message(status),
        "iterative controller setting small_gain_s_per_pa is out of range: allowed [0, 1e-5] s/Pa"
    );
    assert_eq!(set(c, "small_gain_s_per_pa", f64::NAN), status);
    // A value that breaks the range of a setting it bounds has the key's own code.
    let status = set(c, "injection_min_s", 0.09);
    assert_eq!(
        message(status),
        "iterative controller setting injection_min_s is out of range: allowed [sample_period_s, \
         1] s, at most injection_max_s and initial_injection_s"
    );
    assert_eq!(
        message(set(c, "supply_pressure_source", 2.0)),
        "iterative controller setting supply_pressure_source is out of range: allowed 0 (fixed: \
         supply_pressure_pa) or 1 (sensor: the sample's ps_pa)"
    );
    let mut s2 = storage();
    let d = init(&mut s2, ON_DEMAND);
    let status = set(d, "max_resparks", 2.5);
    assert_eq!(
        message(status),
        "on-demand controller setting max_resparks is out of range: allowed a whole number in \
         [0, 10]"
    );
    assert_eq!(status, FLPEC_ERR_RANGE_ON_DEMAND + 18);
}

#[test]
fn a_refused_set_changes_nothing() {
    // The same stream with and without refused sets in between gives the same commands.
    let mut a = storage();
    let mut b = storage();
    let (ca, cb) = (init(&mut a, ITERATIVE), init(&mut b, ITERATIVE));
    assert_ne!(set(cb, "injection_min_s", 0.09), FLPEC_OK);
    assert_ne!(set(cb, "timeout_s", -1.0), FLPEC_OK);
    assert_ne!(set(cb, "band_pa", 1.0), FLPEC_OK);
    for k in 0..3000 {
        let s = pulse(k);
        assert_eq!(step(ca, &s), step(cb, &s), "sample {k}");
    }
}

#[test]
fn set_after_the_first_sample_is_refused() {
    let mut s = storage();
    let c = init(&mut s, ON_DEMAND);
    assert_eq!(set(c, "band_pa", 25_000.0), FLPEC_OK);
    assert_eq!(step(c, &REST).0, FLPEC_OK);
    assert_eq!(set(c, "band_pa", 25_000.0), FLPEC_ERR_SET_AFTER_START);
    assert_eq!(set(c, "no_such_key", 1.0), FLPEC_ERR_SET_AFTER_START);
    // Initialising the storage again starts afresh.
    let c = init(&mut s, ON_DEMAND);
    assert_eq!(set(c, "band_pa", 25_000.0), FLPEC_OK);
}

#[test]
fn every_status_has_its_message() {
    let fixed = [
        (FLPEC_OK, "ok"),
        (FLPEC_ERR_NULL, "a pointer argument is NULL"),
        (
            FLPEC_ERR_NOT_A_CONTROLLER,
            "the controller pointer is misaligned or points to storage that \
             flpec_controller_init did not initialise",
        ),
        (
            FLPEC_ERR_KEY_NOT_UTF8,
            "the key is not valid UTF-8 (keys are ASCII names such as \"small_gain_s_per_pa\")",
        ),
        (
            FLPEC_ERR_SET_AFTER_START,
            "flpec_controller_set after the first sample: the settings are fixed once the \
             controller runs (initialise the storage again to start afresh)",
        ),
    ];
    for (status, text) in fixed {
        assert_eq!(message(status), text, "{status}");
    }
    // The unknown-key messages list exactly the keys the controllers take.
    for (status, kind) in [
        (FLPEC_ERR_UNKNOWN_KEY_ITERATIVE, ControllerKind::Iterative),
        (FLPEC_ERR_UNKNOWN_KEY_ON_DEMAND, ControllerKind::OnDemand),
    ] {
        let names: Vec<&str> = kind.keys().iter().map(|k| k.name).collect();
        assert_eq!(
            message(status),
            format!(
                "not a setting of the {} controller; its settings: {}",
                kind.as_str(),
                names.join(", ")
            )
        );
    }
    for (base, kind) in [
        (FLPEC_ERR_RANGE_ITERATIVE, ControllerKind::Iterative),
        (FLPEC_ERR_RANGE_ON_DEMAND, ControllerKind::OnDemand),
    ] {
        for (i, key) in kind.keys().iter().enumerate() {
            assert_eq!(message(base + i as i32), key.message(), "{}", key.name);
        }
        let past = base + kind.keys().len() as i32;
        assert!(message(past).starts_with("unknown status code"));
    }
    for unknown in [-1, 7, 99, 150, 300, i32::MIN, i32::MAX] {
        assert_eq!(
            message(unknown),
            "unknown status code (not one flpec_control returns)"
        );
    }
}

/// A synthetic stream: a stroke-like `P_p` with a few dropouts and a clock jump.
fn pulse(k: usize) -> flpec_sample {
    let t = k as f64 * 1e-4;
    let pp = 101_325.0 + 6e5 * (0.5 - 0.5 * (t * 2.0 * std::f64::consts::PI * 20.0).cos());
    flpec_sample {
        t_s: if k == 1500 { 5.0 } else { t },
        pc_pa: if k % 97 == 0 { f64::NAN } else { pp * 1.2 },
        pe_pa: pp * 0.9,
        pp_pa: if k % 301 == 0 { f64::NAN } else { pp },
        ps_pa: 5.8e5 + (k % 13) as f64 * 100.0,
    }
}

#[test]
fn it_steps_the_rust_controller_with_the_scenario_defaults() {
    for (kind, ckind) in [
        (ControllerKind::Iterative, ITERATIVE),
        (ControllerKind::OnDemand, ON_DEMAND),
    ] {
        let mut s = storage();
        let c = init(&mut s, ckind);
        assert_eq!(set(c, "timeout_s", 0.05), FLPEC_OK);
        let mut settings = default_settings(kind);
        settings.set("timeout_s", 0.05).unwrap();
        let mut rust = settings.controller().unwrap();
        let mut on = 0;
        for k in 0..20_000 {
            let s = pulse(k);
            let (status, out) = step(c, &s);
            assert_eq!(status, FLPEC_OK);
            let r = rust
                .on_sample(&Sample {
                    t_s: s.t_s,
                    pc_pa: s.pc_pa,
                    pe_pa: s.pe_pa,
                    pp_pa: s.pp_pa,
                    ps_pa: s.ps_pa,
                })
                .commands;
            let expected = flpec_commands {
                injector_open: r.injector_open.into(),
                exhaust_open: r.exhaust_open.into(),
                spark: r.spark.into(),
            };
            assert_eq!(out, expected, "{kind:?} sample {k}");
            on += usize::from(out.injector_open + out.spark);
        }
        assert!(on > 0, "{kind:?}: the stream never fired anything");
    }
}

#[test]
fn storage_on_the_stack_works_too() {
    let mut storage = MaybeUninit::<Storage>::uninit();
    let c = unsafe { flpec_controller_init(storage.as_mut_ptr().cast(), 4096, ITERATIVE.into()) };
    assert!(!c.is_null());
    assert_eq!(
        step(c, &REST),
        (FLPEC_OK, {
            flpec_commands {
                injector_open: 1,
                ..Default::default()
            }
        })
    );
}
