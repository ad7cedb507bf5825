//! `modelDescription.xml` for FMI 2.0 and 3.0, the instantiation token, and the files an FMU
//! carries besides its binary.

use std::fmt::Write;

use crate::model::{Fmi, Model, Role, Ty};

/// The model identifier: the binary is `binaries/<platform>/flpec.<so|dylib|dll>`.
pub const MODEL_IDENTIFIER: &str = "flpec";

/// The resolved scenario inside the FMU, relative to `resources/`.
pub const SCENARIO_FILE: &str = "scenario.toml";

/// Which FMU it is (`mode = "closed-loop"` or `"plant-only"`), relative to `resources/`.
pub const MODE_FILE: &str = "flpec-fmu.toml";

/// The text of [`MODE_FILE`] for `model`.
pub fn mode_file(model: &Model) -> String {
    format!("mode = \"{}\"\n", model.mode())
}

/// The GUID (FMI 2.0) / instantiation token (FMI 3.0): a hash of the version, the mode and
/// the scenario text the FMU carries, so the binary can tell a modelDescription that does not
/// belong to its resources. 128 bits of FNV-1a (two 64-bit passes), as a GUID.
pub fn token(fmi: Fmi, mode: &str, scenario_text: &str) -> String {
    let text = format!(
        "flpec-fmu {} {fmi:?} {mode}\n{scenario_text}",
        env!("CARGO_PKG_VERSION")
    );
    let fnv = |basis: u64| {
        text.bytes().fold(basis, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    let (a, b) = (fnv(0xcbf2_9ce4_8422_2325), fnv(0x84222325_cbf29ce4));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A number as XML Schema's `xs:double` spells it (shortest round-trip form).
fn number(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "INF" } else { "-INF" }.into()
    } else {
        format!("{v:e}")
    }
}

/// The `modelDescription.xml` of `model` for `fmi`, with `token` as its GUID /
/// instantiation token.
pub fn model_description(model: &Model, fmi: Fmi, token: &str) -> String {
    let s = &model.scenario;
    let mut x = String::new();
    let what = if model.plant_only {
        "the plant and its sensors; the commands are inputs"
    } else {
        "the plant, its sensors and the scenario's controller"
    };
    let description = format!("{}: {} ({what})", s.name, s.description);
    let name = format!("flpec {} ({})", s.name, model.mode());
    let tool = format!("flpec {}", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    match fmi {
        Fmi::V2 => {
            let _ = writeln!(
                x,
                r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{token}" description="{}" generationTool="{}" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
                escape(&name),
                escape(&description),
                escape(&tool)
            );
            let _ = writeln!(
                x,
                r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>"#
            );
        }
        Fmi::V3 => {
            let _ = writeln!(
                x,
                r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" instantiationToken="{token}" description="{}" generationTool="{}" variableNamingConvention="structured">"#,
                escape(&name),
                escape(&description),
                escape(&tool)
            );
            let _ = writeln!(
                x,
                r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" hasEventMode="false" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false" fixedInternalStep="false"/>"#
            );
        }
    }
    let mut units: Vec<_> = model.vars.iter().filter_map(|v| v.unit).collect();
    units.sort_by_key(|u| u.symbol);
    units.dedup();
    if !units.is_empty() {
        let _ = writeln!(x, "  <UnitDefinitions>");
        for u in units {
            let mut base = String::new();
            for (name, e) in ["kg", "m", "s", "K"].iter().zip(u.base) {
                if e != 0 {
                    let _ = write!(base, r#" {name}="{e}""#);
                }
            }
            if u.symbol == "rad" {
                base.push_str(r#" rad="1""#);
            }
            let _ = writeln!(
                x,
                r#"    <Unit name="{}"><BaseUnit{base}/></Unit>"#,
                escape(u.symbol)
            );
        }
        let _ = writeln!(x, "  </UnitDefinitions>");
    }
    // The same categories in both versions.
    let _ = writeln!(x, "  <LogCategories>");
    let _ = writeln!(
        x,
        r#"    <Category name="logStatusError" description="an error: what was refused or failed, naming the variable"/>"#
    );
    let _ = writeln!(
        x,
        r#"    <Category name="logAll" description="initialisation and the scenario's changed start values"/>"#
    );
    let _ = writeln!(x, "  </LogCategories>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stopTime="{}" stepSize="{}"/>"#,
        number(s.simulation.t_end_s),
        number(s.simulation.output_interval_s)
    );
    let _ = writeln!(x, "  <ModelVariables>");
    if fmi == Fmi::V3 {
        let _ = writeln!(
            x,
            r#"    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="simulated time" unit="s"/>"#
        );
    }
    for v in &model.vars {
        let (causality, variability, initial) = match (&v.role, v.ty) {
            (Role::Parameter, _) => ("parameter", "fixed", Some("exact")),
            (Role::Output(_), Ty::Real) => ("output", "continuous", None),
            (Role::Output(_), _) => ("output", "discrete", None),
            (Role::Input(_), Ty::Real) => ("input", "continuous", None),
            (Role::Input(_), _) => ("input", "discrete", None),
        };
        let start = match (&v.role, v.ty) {
            (Role::Output(_), _) => None,
            (_, Ty::Boolean) => Some(if v.start != 0.0 { "true" } else { "false" }.to_string()),
            (_, Ty::Integer) => Some(format!("{}", v.start as i64)),
            (_, Ty::Real) => Some(number(v.start)),
        };
        let unit = v
            .unit
            .filter(|_| v.ty == Ty::Real)
            .map(|u| format!(r#" unit="{}""#, escape(u.symbol)))
            .unwrap_or_default();
        let bound = |name: &str, b: Option<f64>| match (b, v.ty) {
            (Some(b), Ty::Integer) => format!(r#" {name}="{}""#, b as i64),
            (Some(b), Ty::Real) => format!(r#" {name}="{}""#, number(b)),
            _ => String::new(),
        };
        let unit = format!("{unit}{}{}", bound("min", v.min), bound("max", v.max));
        let initial = initial
            .map(|i| format!(r#" initial="{i}""#))
            .unwrap_or_default();
        let head = format!(
            r#"name="{}" valueReference="{}" description="{}" causality="{causality}" variability="{variability}"{initial}"#,
            escape(&v.name),
            v.vr,
            escape(&v.description)
        );
        match fmi {
            Fmi::V2 => {
                let start = start
                    .map(|s| format!(r#" start="{s}""#))
                    .unwrap_or_default();
                let _ = writeln!(
                    x,
                    r#"    <ScalarVariable {head}><{}{unit}{start}/></ScalarVariable>"#,
                    v.ty.name()
                );
            }
            Fmi::V3 => {
                let element = match v.ty {
                    Ty::Real => "Float64",
                    Ty::Integer => "Int32",
                    Ty::Boolean => "Boolean",
                };
                let start = start
                    .map(|s| format!(r#" start="{s}""#))
                    .unwrap_or_default();
                let _ = writeln!(x, r#"    <{element} {head}{unit}{start}/>"#);
            }
        }
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    let outputs: Vec<_> = model
        .vars
        .iter()
        .filter(|v| matches!(v.role, Role::Output(_)))
        .collect();
    match fmi {
        Fmi::V2 => {
            // FMI 2.0 indices count ScalarVariables from 1: the value reference here.
            let _ = writeln!(x, "    <Outputs>");
            for v in &outputs {
                let _ = writeln!(x, r#"      <Unknown index="{}"/>"#, v.vr);
            }
            let _ = writeln!(x, "    </Outputs>");
            let _ = writeln!(x, "    <InitialUnknowns>");
            for v in &outputs {
                let _ = writeln!(x, r#"      <Unknown index="{}"/>"#, v.vr);
            }
            let _ = writeln!(x, "    </InitialUnknowns>");
        }
        Fmi::V3 => {
            for v in &outputs {
                let _ = writeln!(x, r#"    <Output valueReference="{}"/>"#, v.vr);
            }
            for v in &outputs {
                let _ = writeln!(x, r#"    <InitialUnknown valueReference="{}"/>"#, v.vr);
            }
        }
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}
