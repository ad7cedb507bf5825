//! The FMI 3.0 co-simulation functions, exported by hand (signatures as in the standard's
//! `fmi3FunctionTypes.h`). Value reference 0 is `time`. Every function catches panics.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::instance::{Instance, Phase, Saved, Status};
use crate::model::{Fmi, Ty};

type Inst = *mut c_void;
type Vr = u32;
type Fmi3Status = c_int;

/// `fmi3LogMessageCallback`.
type LogMessage = unsafe extern "C" fn(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
);

const FMI3_ERROR: Fmi3Status = Status::Error as c_int;
const FMI3_FATAL: Fmi3Status = Status::Fatal as c_int;

fn cstring(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

fn with(c: Inst, f: impl FnOnce(&mut Instance) -> Status) -> Fmi3Status {
    if c.is_null() {
        return FMI3_ERROR;
    }
    // SAFETY: a non-null instance is one `fmi3InstantiateCoSimulation` returned and the
    // importer has not freed.
    let instance = unsafe { &mut *(c as *mut Instance) };
    match catch_unwind(AssertUnwindSafe(|| f(&mut *instance))) {
        Ok(s) => s as c_int,
        Err(_) => {
            instance.fail();
            instance.log(Status::Fatal, "internal error (a panic inside the FMU)");
            FMI3_FATAL
        }
    }
}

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

/// Read `vrs` as `ty` into `out` (converted by `put`); `time` (0) is read as a Float64.
fn get<T>(
    i: &mut Instance,
    vrs: Option<&[Vr]>,
    out: Option<&mut [T]>,
    n_values: usize,
    ty: Ty,
    put: impl Fn(f64) -> T,
) -> Result<(), String> {
    let (Some(vrs), Some(out)) = (vrs, out) else {
        return Err("a null array with a non-zero count".into());
    };
    if n_values != vrs.len() {
        return Err(format!(
            "nValues = {n_values} for {} value references: every variable is a scalar",
            vrs.len()
        ));
    }
    for (vr, o) in vrs.iter().zip(out.iter_mut()) {
        *o = put(if *vr == 0 && ty == Ty::Real {
            i.time_s()
        } else {
            i.get(*vr, ty)?
        });
    }
    Ok(())
}

fn set(i: &mut Instance, vrs: Option<&[Vr]>, values: &[f64], ty: Ty) -> Result<(), String> {
    let Some(vrs) = vrs else {
        return Err("a null array with a non-zero count".into());
    };
    if values.len() != vrs.len() {
        return Err(format!(
            "nValues = {} for {} value references: every variable is a scalar",
            values.len(),
            vrs.len()
        ));
    }
    for (vr, x) in vrs.iter().zip(values) {
        if *vr == 0 {
            return Err(
                "time (value reference 0) is the independent variable: it cannot be set".into(),
            );
        }
        i.set(*vr, ty, *x)?;
    }
    i.commit_inputs()
}

/// `fmi3GetVersion`.
#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3InstantiateCoSimulation`: `resourcePath` is a directory path.
///
/// # Safety
/// The pointers are the importer's, as FMI 3.0 defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    _instance_name: *const c_char,
    token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate: *const Vr,
    _n_required_intermediate: usize,
    env: *mut c_void,
    log_message: Option<LogMessage>,
    _intermediate_update: *mut c_void,
) -> Inst {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let text = |p: *const c_char| {
            if p.is_null() {
                String::new()
            } else {
                CStr::from_ptr(p).to_string_lossy().into_owned()
            }
        };
        let env = env as usize;
        let log: crate::instance::Log = Box::new(move |status, category, message| {
            if let Some(log_message) = log_message {
                let (category, message) = (cstring(category), cstring(message));
                log_message(
                    env as *mut c_void,
                    status as c_int,
                    category.as_ptr(),
                    message.as_ptr(),
                );
            }
        });
        if event_mode_used {
            log(
                Status::Error,
                "logStatusError",
                "eventModeUsed: this FMU has no event mode (hasEventMode = false)",
            );
            return std::ptr::null_mut();
        }
        let path = text(resource_path);
        let dir = if path.starts_with("file:") {
            crate::uri_to_path(&path)
        } else if path.is_empty() {
            None
        } else {
            Some(std::path::PathBuf::from(path.clone()))
        };
        let Some(dir) = dir else {
            log(
                Status::Error,
                "logStatusError",
                &format!("resourcePath {path:?} is not the FMU's resources directory"),
            );
            return std::ptr::null_mut();
        };
        match Instance::new(Fmi::V3, &dir, &text(token), log, logging_on) {
            Ok(instance) => {
                instance.log(Status::Ok, "instantiated");
                Box::into_raw(Box::new(instance)) as Inst
            }
            Err((log, message)) => {
                log(Status::Error, "logStatusError", &message);
                std::ptr::null_mut()
            }
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi3InstantiateModelExchange`: not provided (co-simulation only).
#[no_mangle]
pub extern "C" fn fmi3InstantiateModelExchange() -> Inst {
    std::ptr::null_mut()
}

/// `fmi3InstantiateScheduledExecution`: not provided (co-simulation only).
#[no_mangle]
pub extern "C" fn fmi3InstantiateScheduledExecution() -> Inst {
    std::ptr::null_mut()
}

/// `fmi3FreeInstance`.
///
/// # Safety
/// `c` is null or an instance from `fmi3InstantiateCoSimulation`, not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: Inst) {
    if !c.is_null() {
        let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(c as *mut Instance))));
    }
}

/// `fmi3SetDebugLogging`.
#[no_mangle]
pub extern "C" fn fmi3SetDebugLogging(
    c: Inst,
    logging_on: bool,
    _n: usize,
    _categories: *const *const c_char,
) -> Fmi3Status {
    with(c, |i| {
        i.logging_on = logging_on;
        Status::Ok
    })
}

/// `fmi3EnterInitializationMode`: `startTime` must be 0; `stopTime`, if defined, is the end.
#[no_mangle]
pub extern "C" fn fmi3EnterInitializationMode(
    c: Inst,
    _tolerance_defined: bool,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: bool,
    stop_time: f64,
) -> Fmi3Status {
    with(c, |i| {
        let r = i
            .setup(start_time, stop_time_defined.then_some(stop_time))
            .and_then(|_| i.enter_initialization());
        i.status(r)
    })
}

/// `fmi3ExitInitializationMode`: the start values are validated; then step mode.
#[no_mangle]
pub extern "C" fn fmi3ExitInitializationMode(c: Inst) -> Fmi3Status {
    with(c, |i| {
        let r = i.exit_initialization();
        i.status(r)
    })
}

/// `fmi3EnterStepMode`: the FMU is in step mode after initialisation already.
#[no_mangle]
pub extern "C" fn fmi3EnterStepMode(c: Inst) -> Fmi3Status {
    with(c, |i| {
        if i.phase() == Phase::Step {
            Status::Ok
        } else {
            i.status(Err(format!(
                "fmi3EnterStepMode is not allowed in the {:?} state",
                i.phase()
            )))
        }
    })
}

/// `fmi3Terminate`.
#[no_mangle]
pub extern "C" fn fmi3Terminate(c: Inst) -> Fmi3Status {
    with(c, |i| {
        let r = i.terminate();
        i.status(r)
    })
}

/// `fmi3Reset`.
#[no_mangle]
pub extern "C" fn fmi3Reset(c: Inst) -> Fmi3Status {
    with(c, |i| {
        i.reset();
        Status::Ok
    })
}

/// `fmi3GetFloat64`.
///
/// # Safety
/// The arrays hold the counts given.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: Inst,
    vr: *const Vr,
    n_vr: usize,
    values: *mut f64,
    n_values: usize,
) -> Fmi3Status {
    with(c, |i| {
        let r = get(
            i,
            slice(vr, n_vr),
            slice_mut(values, n_values),
            n_values,
            Ty::Real,
            |x| x,
        );
        i.status(r)
    })
}

/// `fmi3GetInt32`.
///
/// # Safety
/// The arrays hold the counts given.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    c: Inst,
    vr: *const Vr,
    n_vr: usize,
    values: *mut i32,
    n_values: usize,
) -> Fmi3Status {
    with(c, |i| {
        let r = get(
            i,
            slice(vr, n_vr),
            slice_mut(values, n_values),
            n_values,
            Ty::Integer,
            |x| x as i32,
        );
        i.status(r)
    })
}

/// `fmi3GetBoolean`.
///
/// # Safety
/// The arrays hold the counts given.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    c: Inst,
    vr: *const Vr,
    n_vr: usize,
    values: *mut bool,
    n_values: usize,
) -> Fmi3Status {
    with(c, |i| {
        let r = get(
            i,
            slice(vr, n_vr),
            slice_mut(values, n_values),
            n_values,
            Ty::Boolean,
            |x| x != 0.0,
        );
        i.status(r)
    })
}

/// `fmi3SetFloat64`: parameters before `fmi3ExitInitializationMode`.
///
/// # Safety
/// The arrays hold the counts given.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: Inst,
    vr: *const Vr,
    n_vr: usize,
    values: *const f64,
    n_values: usize,
) -> Fmi3Status {
    with(c, |i| {
        let r = match slice(values, n_values) {
            Some(v) => set(i, slice(vr, n_vr), v, Ty::Real),
            None => Err("fmi3SetFloat64: a null value array".into()),
        };
        i.status(r)
    })
}

/// `fmi3SetInt32`.
///
/// # Safety
/// The arrays hold the counts given.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    c: Inst,
    vr: *const Vr,
    n_vr: usize,
    values: *const i32,
    n_values: usize,
) -> Fmi3Status {
    with(c, |i| {
        let r = match slice(values, n_values) {
            Some(v) => {
                let v: Vec<f64> = v.iter().map(|x| f64::from(*x)).collect();
                set(i, slice(vr, n_vr), &v, Ty::Integer)
            }
            None => Err("fmi3SetInt32: a null value array".into()),
        };
        i.status(r)
    })
}

/// `fmi3SetBoolean`: the plant-only FMU's commands, held from now on.
///
/// # Safety
/// The arrays hold the counts given.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    c: Inst,
    vr: *const Vr,
    n_vr: usize,
    values: *const bool,
    n_values: usize,
) -> Fmi3Status {
    with(c, |i| {
        let r = match slice(values, n_values) {
            Some(v) => {
                let v: Vec<f64> = v.iter().map(|x| f64::from(u8::from(*x))).collect();
                set(i, slice(vr, n_vr), &v, Ty::Boolean)
            }
            None => Err("fmi3SetBoolean: a null value array".into()),
        };
        i.status(r)
    })
}

/// `fmi3DoStep`.
///
/// # Safety
/// The out-pointers are null or point to the importer's variables.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    c: Inst,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Fmi3Status {
    with(c, |i| {
        let r = i.do_step(current_communication_point, communication_step_size);
        let failed = i.phase() == Phase::Failed;
        for (p, v) in [
            (event_handling_needed, false),
            (terminate_simulation, failed),
            (early_return, false),
        ] {
            if !p.is_null() {
                *p = v;
            }
        }
        if !last_successful_time.is_null() {
            *last_successful_time = i.time_s();
        }
        i.status(r)
    })
}

/// The functions this FMU does not provide (its modelDescription says so, or it has no
/// variables of the type): an error status and a message naming the function. They take
/// the instance only (the C calling convention lets a callee ignore the arguments after it).
macro_rules! unsupported {
    ($($name:ident: $why:literal),* $(,)?) => {$(
        #[doc = concat!("`", stringify!($name), "`: not provided (", $why, ").")]
        #[no_mangle]
        pub extern "C" fn $name(c: Inst) -> Fmi3Status {
            with(c, |i| {
                i.log(Status::Error, concat!(stringify!($name), " is not provided: ", $why));
                Status::Error
            })
        }
    )*};
}

unsupported! {
    fmi3EnterEventMode: "hasEventMode = false",
    fmi3GetFloat32: "no Float32 variables",
    fmi3GetInt8: "no Int8 variables",
    fmi3GetUInt8: "no UInt8 variables",
    fmi3GetInt16: "no Int16 variables",
    fmi3GetUInt16: "no UInt16 variables",
    fmi3GetUInt32: "no UInt32 variables",
    fmi3GetInt64: "no Int64 variables",
    fmi3GetUInt64: "no UInt64 variables",
    fmi3GetString: "no String variables",
    fmi3GetBinary: "no Binary variables",
    fmi3GetClock: "no Clock variables",
    fmi3SetFloat32: "no Float32 variables",
    fmi3SetInt8: "no Int8 variables",
    fmi3SetUInt8: "no UInt8 variables",
    fmi3SetInt16: "no Int16 variables",
    fmi3SetUInt16: "no UInt16 variables",
    fmi3SetUInt32: "no UInt32 variables",
    fmi3SetInt64: "no Int64 variables",
    fmi3SetUInt64: "no UInt64 variables",
    fmi3SetString: "no String variables",
    fmi3SetBinary: "no Binary variables",
    fmi3SetClock: "no Clock variables",
    fmi3GetNumberOfVariableDependencies: "no dependency information",
    fmi3GetVariableDependencies: "no dependency information",
    fmi3SerializedFMUStateSize: "canSerializeFMUState = false",
    fmi3SerializeFMUState: "canSerializeFMUState = false",
    fmi3DeserializeFMUState: "canSerializeFMUState = false",
    fmi3GetDirectionalDerivative: "providesDirectionalDerivatives = false",
    fmi3GetAdjointDerivative: "providesAdjointDerivatives = false",
    fmi3EnterConfigurationMode: "no structural parameters",
    fmi3ExitConfigurationMode: "no structural parameters",
    fmi3GetIntervalDecimal: "no clocks",
    fmi3GetIntervalFraction: "no clocks",
    fmi3GetShiftDecimal: "no clocks",
    fmi3GetShiftFraction: "no clocks",
    fmi3SetIntervalDecimal: "no clocks",
    fmi3SetIntervalFraction: "no clocks",
    fmi3SetShiftDecimal: "no clocks",
    fmi3SetShiftFraction: "no clocks",
    fmi3EvaluateDiscreteStates: "hasEventMode = false",
    fmi3UpdateDiscreteStates: "hasEventMode = false",
    fmi3EnterContinuousTimeMode: "co-simulation only",
    fmi3CompletedIntegratorStep: "co-simulation only",
    fmi3SetTime: "co-simulation only",
    fmi3SetContinuousStates: "co-simulation only",
    fmi3GetContinuousStateDerivatives: "co-simulation only",
    fmi3GetEventIndicators: "co-simulation only",
    fmi3GetContinuousStates: "co-simulation only",
    fmi3GetNominalsOfContinuousStates: "co-simulation only",
    fmi3GetNumberOfEventIndicators: "co-simulation only",
    fmi3GetNumberOfContinuousStates: "co-simulation only",
    fmi3GetOutputDerivatives: "no output derivatives",
    fmi3ActivateModelPartition: "co-simulation only",
}

/// `fmi3GetFMUState`: a copy of the instance's whole state (a new one in `*state` if it is
/// null, else the one there overwritten).
///
/// # Safety
/// `state` points to an `fmi3FMUState` that is null or one this function returned for `c`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(c: Inst, state: *mut *mut c_void) -> Fmi3Status {
    if state.is_null() {
        return FMI3_ERROR;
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

/// `fmi3SetFMUState`: back to a state `fmi3GetFMUState` copied.
///
/// # Safety
/// `state` is null or one `fmi3GetFMUState` returned for `c` and not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: Inst, state: *mut c_void) -> Fmi3Status {
    with(c, |i| {
        // SAFETY: as the doc says.
        let result = match (state as *const Saved).as_ref() {
            Some(saved) => i.set_state(saved),
            None => Err("fmi3SetFMUState: a null state".into()),
        };
        i.status(result)
    })
}

/// `fmi3FreeFMUState`: frees `*state` and sets it null (a null one is nothing to free).
///
/// # Safety
/// `state` points to null or to a state `fmi3GetFMUState` returned for `c`, not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(c: Inst, state: *mut *mut c_void) -> Fmi3Status {
    with(c, |_| {
        if !state.is_null() && !(*state).is_null() {
            // SAFETY: as the doc says: a box this library made.
            drop(Box::from_raw(*state as *mut Saved));
            *state = std::ptr::null_mut();
        }
        Status::Ok
    })
}
