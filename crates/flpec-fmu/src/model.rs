//! The FMU's variables, built from a resolved scenario: one table that both the shared
//! library (serving values by value reference) and `flpec fmu` (writing
//! `modelDescription.xml`) read, so the two agree by construction.

use flpec_sim::run::{RunOptions, Stepper};
use flpec_sim::scenario::{key_info, unit_of_key, KeyUnit};
use flpec_sim::{Scenario, SimError};

/// Which FMI version an FMU is written for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fmi {
    /// FMI 2.0 co-simulation.
    V2,
    /// FMI 3.0 co-simulation.
    V3,
}

/// The type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    /// `Real` (FMI 2.0) / `Float64` (FMI 3.0).
    Real,
    /// `Integer` (FMI 2.0) / `Int32` (FMI 3.0).
    Integer,
    /// `Boolean`.
    Boolean,
}

impl Ty {
    /// The FMI 2.0 element name.
    pub fn name(self) -> &'static str {
        match self {
            Ty::Real => "Real",
            Ty::Integer => "Integer",
            Ty::Boolean => "Boolean",
        }
    }
}

/// An input: a command a plant-only FMU takes, or the demand on the reservoir.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    /// `injector_open`.
    Injector,
    /// `exhaust_open` (the exhaust solenoid).
    Exhaust,
    /// `spark`: a rising edge ignites.
    Spark,
    /// `load_mdot_kg_per_s` (Real, either mode, with a finite reservoir): a demanded flow out
    /// of the reservoir, held over each communication step.
    LoadDemand,
}

/// The name of the demand input.
pub const LOAD_DEMAND: &str = "load_mdot_kg_per_s";

/// Where an output's value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// A column of the trace (index into [`Stepper::columns`]).
    Column(usize),
    /// The mass delivered to the reservoir since `t = 0` \[kg\].
    PumpedMass,
    /// `sum E_c` of the sparks that ignited since `t = 0` \[J\].
    FuelEnergy,
}

/// What a variable is.
#[derive(Clone, Debug, PartialEq)]
pub enum Role {
    /// A numeric scenario key, set as a start value before initialisation.
    Parameter,
    /// An output.
    Output(Source),
    /// A command input (plant-only FMUs).
    Input(Command),
}

/// One variable of the FMU.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// The name: the dotted scenario key or the trace column.
    pub name: String,
    /// Its value reference (unique over all types; 0 is `time` in FMI 3.0).
    pub vr: u32,
    /// Its type.
    pub ty: Ty,
    /// What it is.
    pub role: Role,
    /// Its unit, read from its name (`None`: dimensionless or Boolean).
    pub unit: Option<KeyUnit>,
    /// One line on what it is.
    pub description: String,
    /// Start value (parameters, inputs; Booleans as 0/1).
    pub start: f64,
    /// The least and greatest allowed value, as its owner's table states them
    /// ([`key_info`]; for an Integer only where they fit 32 bits): declared as `min`/`max`.
    /// An open end (`(0, 1]`) is declared at its bound, which the FMU itself still refuses.
    pub min: Option<f64>,
    /// See `min`.
    pub max: Option<f64>,
}

include!(concat!(env!("OUT_DIR"), "/key_docs.rs"));

/// The trace columns that are commands (Booleans).
const COMMAND_COLUMNS: [(&str, Command); 3] = [
    ("injector_open", Command::Injector),
    ("exhaust_open", Command::Exhaust),
    ("spark", Command::Spark),
];

/// Keys that are not parameters of an FMU: the end time is the importer's stop time.
const NOT_PARAMETERS: [&str; 1] = ["simulation.t_end_s"];

/// The FMU of a scenario: closed loop (the scenario's controller inside) or plant only.
#[derive(Clone, Debug)]
pub struct Model {
    /// The resolved scenario.
    pub scenario: Scenario,
    /// `true`: the commands are inputs, the controller is the importer's.
    pub plant_only: bool,
    /// Every variable, in value-reference order (`vars[i].vr == i + 1`).
    pub vars: Vec<Variable>,
}

impl Model {
    /// The variables of `scenario`'s FMU. `Err` if the plant cannot be built, or the scenario
    /// needs files an FMU does not carry (a load's demand profile).
    pub fn new(scenario: &Scenario, plant_only: bool) -> Result<Model, SimError> {
        if let Some(i) = scenario
            .plant
            .loads
            .iter()
            .position(|l| !l.profile_csv.is_empty())
        {
            return Err(SimError::Scenario(flpec_sim::ScenarioError::Range {
                origin: "flpec fmu".into(),
                key: format!("loads[{i}].profile_csv"),
                value: format!("{:?}", scenario.plant.loads[i].profile_csv),
                allowed: "no demand profile (an FMU does not carry the CSV yet)".into(),
            }));
        }
        let stepper = Stepper::plant_only(scenario, &RunOptions::default())?;
        let mut vars = Vec::new();
        let mut push = |name: String, ty, role, unit, description: String, start| {
            let vr = vars.len() as u32 + 1;
            vars.push(Variable {
                name,
                vr,
                ty,
                role,
                unit,
                description,
                start,
                min: None,
                max: None,
            });
        };
        for (key, value, integer) in numeric_keys(scenario) {
            if NOT_PARAMETERS.contains(&key.as_str()) {
                continue;
            }
            let unit = unit_of_key(&key);
            let ty = if integer { Ty::Integer } else { Ty::Real };
            let doc = KEY_DOCS.iter().find(|(k, _)| *k == key).map(|(_, d)| *d);
            let description = match (doc, unit) {
                (Some(d), _) => d.to_string(),
                (None, Some(u)) => format!("scenario key {key}: {} [{}]", u.quantity, u.symbol),
                (None, None) => format!("scenario key {key} (dimensionless)"),
            };
            push(key, ty, Role::Parameter, unit, description, value);
        }
        let engine = stepper.plant().engine();
        let plant_outputs = engine.output_ids().len();
        for (i, name) in stepper.columns().iter().enumerate().skip(1) {
            let command = COMMAND_COLUMNS.iter().find(|(c, _)| c == name);
            if plant_only && command.is_some() {
                continue; // the command is an input
            }
            let description = if i <= plant_outputs {
                engine.output_ids()[i - 1].quantity().to_string()
            } else if name == "spark" {
                "the spark command of the current sample period".to_string()
            } else if let Some((_, c)) = command {
                format!("the {c:?} command held (closed loop: the controller's)").to_lowercase()
            } else {
                format!("{name}: the sensor's last reading")
            };
            let (ty, unit) = if command.is_some() {
                (Ty::Boolean, None)
            } else {
                (Ty::Real, unit_of_key(name))
            };
            push(
                name.clone(),
                ty,
                Role::Output(Source::Column(i)),
                unit,
                description,
                0.0,
            );
        }
        for (name, source, description) in [
            (
                "pumped_mass_kg",
                Source::PumpedMass,
                "mass delivered to the reservoir since t = 0",
            ),
            (
                "fuel_energy_j",
                Source::FuelEnergy,
                "sum of the charge energies of the sparks that ignited since t = 0",
            ),
        ] {
            if !stepper.columns().iter().any(|c| c == name) {
                push(
                    name.into(),
                    Ty::Real,
                    Role::Output(source),
                    unit_of_key(name),
                    description.into(),
                    0.0,
                );
            }
        }
        if plant_only {
            for (name, command) in COMMAND_COLUMNS {
                let description = match command {
                    Command::Injector => "open the injector (held until changed)",
                    Command::Exhaust => "energise the exhaust solenoid (held until changed)",
                    Command::Spark => "spark: a rising edge ignites the charge",
                    Command::LoadDemand => continue, // not a command column
                };
                push(
                    name.into(),
                    Ty::Boolean,
                    Role::Input(command),
                    None,
                    description.into(),
                    0.0,
                );
            }
        }
        if engine.has_reservoir() {
            push(
                LOAD_DEMAND.into(),
                Ty::Real,
                Role::Input(Command::LoadDemand),
                unit_of_key(LOAD_DEMAND),
                "flow drawn from the reservoir by the importer's loads, added to the scenario's \
                 [[loads]] and held over each communication step; delivered in full while the \
                 reservoir is above the atmosphere (ramped to none at it), >= 0"
                    .into(),
                0.0,
            );
        }
        for v in vars.iter_mut().filter(|v| v.role == Role::Parameter) {
            let Some(info) = key_info(&v.name) else {
                continue;
            };
            if !KEY_DOCS.iter().any(|(k, _)| *k == v.name) && !info.words.is_empty() {
                v.description = match v.unit {
                    Some(u) => format!("{} [{}]", info.words, u.symbol),
                    None => info.words.to_string(),
                };
            }
            let fits = |x: &f64| v.ty != Ty::Integer || x.abs() <= f64::from(i32::MAX);
            v.min = info.min.filter(fits);
            v.max = info.max.filter(fits);
        }
        Ok(Model {
            scenario: scenario.clone(),
            plant_only,
            vars,
        })
    }

    /// The variable with value reference `vr`.
    pub fn var(&self, vr: u32) -> Option<&Variable> {
        (vr as usize).checked_sub(1).and_then(|i| self.vars.get(i))
    }

    /// The name of the mode (`closed-loop` or `plant-only`), as `resources/flpec-fmu.toml`
    /// says it.
    pub fn mode(&self) -> &'static str {
        if self.plant_only {
            "plant-only"
        } else {
            "closed-loop"
        }
    }
}

/// Every numeric leaf of the resolved scenario outside arrays: (dotted key, value, is an
/// integer that fits an FMI `Integer`). Integer keys beyond 32 bits are left out.
pub fn numeric_keys(scenario: &Scenario) -> Vec<(String, f64, bool)> {
    let mut out = Vec::new();
    let table = toml::Value::Table(scenario.to_table());
    flpec_sim::scenario::numeric_leaves("", &table, &mut out);
    // An integer key is an FMI Integer when it fits 32 bits (exact in an f64); beyond, left out.
    out.retain(|&(_, v, integer)| {
        !integer || (f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(&v)
    });
    out
}
