//! The FMI 2.0 co-simulation functions, exported by hand (signatures as in the standard's
//! `fmi2FunctionTypes.h`). Every function catches panics: a failure is a status, never an
//! unwind into the importer.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::instance::{Instance, Phase, Saved, Status};
use crate::model::{Fmi, Ty};

type Component = *mut c_void;
type Vr = u32;
type Fmi2Status = c_int;
type Fmi2Boolean = c_int;

/// `fmi2CallbackLogger`: printf-like; the message is passed through `"%s"`.
type Logger = unsafe extern "C" fn(
    env: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
    ...
);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    component_environment: *mut c_void,
}

const FMI2_COSIMULATION: c_int = 1;
const FMI2_ERROR: Fmi2Status = Status::Error as c_int;
const FMI2_FATAL: Fmi2Status = Status::Fatal as c_int;

fn cstring(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

/// Run `f` on the instance behind `c`; a null instance is an error, a panic is fatal.
fn with(c: Component, f: impl FnOnce(&mut Instance) -> Status) -> Fmi2Status {
    if c.is_null() {
        return FMI2_ERROR;
    }
    // SAFETY: a non-null component is one `fmi2Instantiate` returned and the importer has not
    // freed (FMI 2.0 forbids calls after `fmi2FreeInstance`).
    let instance = unsafe { &mut *(c as *mut Instance) };
    match catch_unwind(AssertUnwindSafe(|| f(&mut *instance))) {
        Ok(s) => s as c_int,
        Err(_) => {
            instance.fail();
            instance.log(Status::Fatal, "internal error (a panic inside the FMU)");
            FMI2_FATAL
        }
    }
}

/// The slices behind an importer's pointers; `None` if a pointer is null with `n > 0`.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

fn get_all(
    i: &mut Instance,
    vrs: Option<&[Vr]>,
    out: Option<&mut [f64]>,
    ty: Ty,
) -> Result<(), String> {
    let (Some(vrs), Some(out)) = (vrs, out) else {
        return Err("a null array with a non-zero count".into());
    };
    for (vr, x) in vrs.iter().zip(out.iter_mut()) {
        *x = i.get(*vr, ty)?;
    }
    Ok(())
}

fn set_all(i: &mut Instance, vrs: Option<&[Vr]>, values: &[f64], ty: Ty) -> Result<(), String> {
    let Some(vrs) = vrs else {
        return Err("a null array with a non-zero count".into());
    };
    for (vr, x) in vrs.iter().zip(values) {
        i.set(*vr, ty, *x)?;
    }
    i.commit_inputs()
}

/// `fmi2GetTypesPlatform`.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: co-simulation only; `fmuResourceLocation` is a `file:` URI.
///
/// # Safety
/// The pointers are the importer's, as FMI 2.0 defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let text = |p: *const c_char| {
            if p.is_null() {
                String::new()
            } else {
                CStr::from_ptr(p).to_string_lossy().into_owned()
            }
        };
        let name = text(instance_name);
        let (logger, env) = if functions.is_null() {
            (None, std::ptr::null_mut())
        } else {
            ((*functions).logger, (*functions).component_environment)
        };
        let env = env as usize; // a plain address, so the closure is not tied to a raw pointer
        let c_name = cstring(&name);
        let log: crate::instance::Log = Box::new(move |status, category, message| {
            if let Some(logger) = logger {
                let (category, message) = (cstring(category), cstring(message));
                logger(
                    env as *mut c_void,
                    c_name.as_ptr(),
                    status as c_int,
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    message.as_ptr(),
                );
            }
        });
        if fmu_type != FMI2_COSIMULATION {
            log(
                Status::Error,
                "logStatusError",
                "this FMU is co-simulation only (fmuType must be fmi2CoSimulation)",
            );
            return std::ptr::null_mut();
        }
        let location = text(resource_location);
        let Some(dir) = crate::uri_to_path(&location) else {
            log(
                Status::Error,
                "logStatusError",
                &format!("fmuResourceLocation {location:?} is not a file: URI"),
            );
            return std::ptr::null_mut();
        };
        match Instance::new(Fmi::V2, &dir, &text(guid), log, logging_on != 0) {
            Ok(instance) => {
                instance.log(Status::Ok, "instantiated");
                Box::into_raw(Box::new(instance)) as Component
            }
            Err((log, message)) => {
                log(Status::Error, "logStatusError", &message);
                std::ptr::null_mut()
            }
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` is null or an instance from `fmi2Instantiate`, not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    if !c.is_null() {
        let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(c as *mut Instance))));
    }
}

/// `fmi2SetDebugLogging`: switches the `logAll` messages (errors are always logged).
#[no_mangle]
pub extern "C" fn fmi2SetDebugLogging(
    c: Component,
    logging_on: Fmi2Boolean,
    _n: usize,
    _categories: *const *const c_char,
) -> Fmi2Status {
    with(c, |i| {
        i.logging_on = logging_on != 0;
        Status::Ok
    })
}

/// `fmi2SetupExperiment`: `startTime` must be 0; `stopTime`, if defined, is the end time.
#[no_mangle]
pub extern "C" fn fmi2SetupExperiment(
    c: Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> Fmi2Status {
    with(c, |i| {
        let r = i.setup(start_time, (stop_time_defined != 0).then_some(stop_time));
        i.status(r)
    })
}

/// `fmi2EnterInitializationMode`.
#[no_mangle]
pub extern "C" fn fmi2EnterInitializationMode(c: Component) -> Fmi2Status {
    with(c, |i| {
        let r = i.enter_initialization();
        i.status(r)
    })
}

/// `fmi2ExitInitializationMode`: the start values are validated here.
#[no_mangle]
pub extern "C" fn fmi2ExitInitializationMode(c: Component) -> Fmi2Status {
    with(c, |i| {
        let r = i.exit_initialization();
        i.status(r)
    })
}

/// `fmi2Terminate`.
#[no_mangle]
pub extern "C" fn fmi2Terminate(c: Component) -> Fmi2Status {
    with(c, |i| {
        let r = i.terminate();
        i.status(r)
    })
}

/// `fmi2Reset`.
#[no_mangle]
pub extern "C" fn fmi2Reset(c: Component) -> Fmi2Status {
    with(c, |i| {
        i.reset();
        Status::Ok
    })
}

/// `fmi2GetReal`.
///
/// # Safety
/// The arrays hold `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Component,
    vr: *const Vr,
    n: usize,
    value: *mut f64,
) -> Fmi2Status {
    with(c, |i| {
        let r = get_all(i, slice(vr, n), slice_mut(value, n), Ty::Real);
        i.status(r)
    })
}

/// `fmi2GetInteger`.
///
/// # Safety
/// The arrays hold `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Component,
    vr: *const Vr,
    n: usize,
    value: *mut c_int,
) -> Fmi2Status {
    with(c, |i| {
        let mut x = vec![0.0; n];
        let r = get_all(i, slice(vr, n), Some(&mut x), Ty::Integer);
        match slice_mut(value, n) {
            Some(out) => out.iter_mut().zip(&x).for_each(|(o, x)| *o = *x as c_int),
            None => return i.status(Err("fmi2GetInteger: a null value array".into())),
        }
        i.status(r)
    })
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// The arrays hold `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Component,
    vr: *const Vr,
    n: usize,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    with(c, |i| {
        let mut x = vec![0.0; n];
        let r = get_all(i, slice(vr, n), Some(&mut x), Ty::Boolean);
        match slice_mut(value, n) {
            Some(out) => out
                .iter_mut()
                .zip(&x)
                .for_each(|(o, x)| *o = Fmi2Boolean::from(*x != 0.0)),
            None => return i.status(Err("fmi2GetBoolean: a null value array".into())),
        }
        i.status(r)
    })
}

/// `fmi2GetString`: this FMU has no String variables.
#[no_mangle]
pub extern "C" fn fmi2GetString(
    c: Component,
    vr: *const Vr,
    n: usize,
    _value: *mut *const c_char,
) -> Fmi2Status {
    no_strings(c, vr, n)
}

/// `fmi2SetString`: this FMU has no String variables.
#[no_mangle]
pub extern "C" fn fmi2SetString(
    c: Component,
    vr: *const Vr,
    n: usize,
    _value: *const *const c_char,
) -> Fmi2Status {
    no_strings(c, vr, n)
}

fn no_strings(c: Component, vr: *const Vr, n: usize) -> Fmi2Status {
    with(c, |i| {
        if n == 0 {
            return Status::Ok;
        }
        // SAFETY: the importer passes `n` value references.
        let first = unsafe { slice(vr, n) }.and_then(|s| s.first().copied());
        i.status(Err(format!(
            "value reference {}: this FMU has no String variables",
            first.map_or("?".into(), |v| v.to_string())
        )))
    })
}

/// `fmi2SetReal`: parameters before `fmi2ExitInitializationMode`.
///
/// # Safety
/// The arrays hold `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Component,
    vr: *const Vr,
    n: usize,
    value: *const f64,
) -> Fmi2Status {
    with(c, |i| {
        let r = match slice(value, n) {
            Some(v) => set_all(i, slice(vr, n), v, Ty::Real),
            None => Err("fmi2SetReal: a null value array".into()),
        };
        i.status(r)
    })
}

/// `fmi2SetInteger`.
///
/// # Safety
/// The arrays hold `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Component,
    vr: *const Vr,
    n: usize,
    value: *const c_int,
) -> Fmi2Status {
    with(c, |i| {
        let r = match slice(value, n) {
            Some(v) => {
                let v: Vec<f64> = v.iter().map(|x| f64::from(*x)).collect();
                set_all(i, slice(vr, n), &v, Ty::Integer)
            }
            None => Err("fmi2SetInteger: a null value array".into()),
        };
        i.status(r)
    })
}

/// `fmi2SetBoolean`: the plant-only FMU's commands, held from now on.
///
/// # Safety
/// The arrays hold `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Component,
    vr: *const Vr,
    n: usize,
    value: *const Fmi2Boolean,
) -> Fmi2Status {
    with(c, |i| {
        let r = match slice(value, n) {
            Some(v) => {
                let v: Vec<f64> = v.iter().map(|x| f64::from(u8::from(*x != 0))).collect();
                set_all(i, slice(vr, n), &v, Ty::Boolean)
            }
            None => Err("fmi2SetBoolean: a null value array".into()),
        };
        i.status(r)
    })
}

/// `fmi2DoStep`.
#[no_mangle]
pub extern "C" fn fmi2DoStep(
    c: Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: Fmi2Boolean,
) -> Fmi2Status {
    with(c, |i| {
        let r = i.do_step(current_communication_point, communication_step_size);
        i.status(r)
    })
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` (2) is the time reached.
///
/// # Safety
/// `value` points to a double.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Component,
    kind: c_int,
    value: *mut f64,
) -> Fmi2Status {
    with(c, |i| {
        if kind == 2 && !value.is_null() {
            *value = i.time_s();
            Status::Ok
        } else {
            Status::Discard
        }
    })
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` (3) is true once a step failed.
///
/// # Safety
/// `value` points to an `fmi2Boolean`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Component,
    kind: c_int,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    with(c, |i| {
        if kind == 3 && !value.is_null() {
            *value = Fmi2Boolean::from(i.phase() == Phase::Failed);
            Status::Ok
        } else {
            Status::Discard
        }
    })
}

/// The functions this FMU does not provide (its modelDescription says so): an error status
/// and a message naming the function. They take the instance only (the C calling convention
/// lets a callee ignore the arguments after it).
macro_rules! unsupported {
    ($($name:ident: $why:literal),* $(,)?) => {$(
        #[doc = concat!("`", stringify!($name), "`: not provided (", $why, ").")]
        #[no_mangle]
        pub extern "C" fn $name(c: Component) -> Fmi2Status {
            with(c, |i| {
                i.log(Status::Error, concat!(stringify!($name), " is not provided: ", $why));
                Status::Error
            })
        }
    )*};
}

unsupported! {
    fmi2SerializedFMUstateSize: "canSerializeFMUstate = false",
    fmi2SerializeFMUstate: "canSerializeFMUstate = false",
    fmi2DeSerializeFMUstate: "canSerializeFMUstate = false",
    fmi2GetDirectionalDerivative: "providesDirectionalDerivative = false",
    fmi2SetRealInputDerivatives: "canInterpolateInputs = false",
    fmi2GetRealOutputDerivatives: "maxOutputDerivativeOrder = 0",
    fmi2CancelStep: "doStep is synchronous",
    fmi2GetStatus: "doStep is synchronous",
    fmi2GetIntegerStatus: "doStep is synchronous",
    fmi2GetStringStatus: "doStep is synchronous",
}

/// `fmi2GetFMUstate`: a copy of the instance's whole state (a new one in `*state` if it is
/// null, else the one there overwritten).
///
/// # Safety
/// `state` points to an `fmi2FMUstate` that is null or one this function returned for `c`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut *mut c_void) -> Fmi2Status {
    if state.is_null() {
        return FMI2_ERROR;
    }
    with(c, |i| {
        // SAFETY: a non-null `*state` is a `Saved` this function boxed and has not freed.
        let old = (*state as *mut Saved).as_mut();
        match i.get_state(old) {
            Ok(Some(saved)) => {
                *state = Box::into_raw(Box::new(saved)) as *mut c_void;
                Status::Ok
            }
            result => i.status(result.map(|_| ())),
        }
    })
}

/// `fmi2SetFMUstate`: back to a state `fmi2GetFMUstate` copied.
///
/// # Safety
/// `state` is null or one `fmi2GetFMUstate` returned for `c` and not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, state: *mut c_void) -> Fmi2Status {
    with(c, |i| {
        // SAFETY: as the doc says.
        let result = match (state as *const Saved).as_ref() {
            Some(saved) => i.set_state(saved),
            None => Err("fmi2SetFMUstate: a null state".into()),
        };
        i.status(result)
    })
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it null (a null one is nothing to free).
///
/// # Safety
/// `state` points to null or to a state `fmi2GetFMUstate` returned for `c`, not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, state: *mut *mut c_void) -> Fmi2Status {
    with(c, |_| {
        if !state.is_null() && !(*state).is_null() {
            // SAFETY: as the doc says: a box this library made.
            drop(Box::from_raw(*state as *mut Saved));
            *state = std::ptr::null_mut();
        }
        Status::Ok
    })
}
