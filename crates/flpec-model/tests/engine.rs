//! The assembled engine (issue 3, "The assembled engine"), driven through the plant stepper
//! as the simulator's run loop drives it.
//!
//! - every valve shut, no combustion: mass to round-off, energy to the integration tolerance;
//! - a stroke driven by a spark, everything running: both balances close, the valve lifts off,
//!   the pump delivers;
//! - the chamber alone: the choked filling rate of MODEL.md 11, exactly;
//! - the combustion valve lifts off exactly at `(P_c - P_e) A_cv = F_M0 + F_EM`;
//! - every state named with its unit;
//! - the open-chamber test reproduces the paper's `E_c = 130.2 J`.

use flpec_model::engine::layout::acc;
use flpec_model::engine::{Balance, Configuration, Engine, Inputs, Part, Spark, Transition};
use flpec_model::mechanics::{Contact, LiquidPiston};
use flpec_model::params::{ChargeBasis, PlantParams};
use flpec_model::plant::{Actuators, Ignition, Plant, PlantEvent};
use flpec_ode::{Method, Options, System};

// ---------------------------------------------------------------------------------------------
// The engine driven through the plant stepper, as the run loop drives it.
// ---------------------------------------------------------------------------------------------

/// One integration of the engine: the plant and what happened so far.
struct Run {
    plant: Plant,
    held: Actuators,
    sparks: Vec<Spark>,
    /// Every mode change, with its time and the settled state there.
    transitions: Vec<(f64, Transition, Vec<f64>)>,
}

impl Run {
    /// Assemble, take the initial state of paper 4.2, let `edit` change it, start the plant at
    /// `t = 0` and apply the inputs. Steps land on every time the tests stop at.
    fn start(
        params: PlantParams,
        configuration: Configuration,
        inputs: Inputs,
        options: Options,
        edit: impl FnOnce(&Engine, &mut [f64]),
    ) -> Run {
        let mut engine = Engine::new(params, configuration).expect("valid parameters");
        let mut y = engine.initial_state();
        edit(&engine, &mut y);
        let mut plant = Plant::from_state(engine, y, options).expect("plant starts");
        plant.set_land_on_targets(true);
        let mut run = Run {
            plant,
            held: Actuators::default(),
            sparks: Vec::new(),
            transitions: Vec::new(),
        };
        run.apply(Some(inputs), false);
        run
    }

    /// Integrate to `t_stop`; `observe` sees the plant at every step's end (after the reset
    /// map, at an event).
    fn run_to(&mut self, t_stop: f64, mut observe: impl FnMut(&Plant)) {
        while self.plant.t_s() < t_stop {
            self.plant
                .advance_one_step(t_stop)
                .unwrap_or_else(|e| panic!("{e}"));
            self.collect();
            observe(&self.plant);
        }
    }

    /// At the current time: change the inputs and/or spark, settle, restart.
    fn apply(&mut self, inputs: Option<Inputs>, spark: bool) {
        if let Some(i) = inputs {
            self.held.injector_open = i.injector_open;
            self.held.exhaust_solenoid_on = i.exhaust_solenoid_on;
        }
        self.held.spark = spark;
        let applied = self.plant.apply(self.held).expect("commands apply");
        if let Some(Ignition::Fired(s)) = applied.ignition {
            self.sparks.push(s);
        }
        self.collect();
    }

    fn collect(&mut self) {
        let y = self.plant.state().to_vec();
        for e in self.plant.drain_events().collect::<Vec<_>>() {
            if let PlantEvent::Transition {
                t_s,
                part,
                from,
                to,
                impact_velocity,
                impact_loss_j,
                ..
            } = e
            {
                let tr = Transition {
                    part,
                    from,
                    to,
                    impact_velocity,
                    impact_loss_j,
                };
                self.transitions.push((t_s, tr, y.clone()));
            }
        }
    }

    fn balance(&self) -> Balance {
        self.plant.balance()
    }

    fn transitions_of(&self, part: Part) -> impl Iterator<Item = &(f64, Transition, Vec<f64>)> {
        self.transitions
            .iter()
            .filter(move |(_, tr, _)| tr.part == part)
    }
}

fn options(method: Method, rtol: f64) -> Options {
    // `atol` well below `rtol` (per state, times its nominal scale), so that `rtol` governs.
    Options {
        method,
        rtol,
        atol: 1e-3 * rtol,
        ..Options::default()
    }
}

fn injector_open() -> Inputs {
    Inputs {
        injector_open: true,
        ..Inputs::default()
    }
}

/// The full device with its gas springs closed: pump check valves and breathe-in at zero area.
fn closed_device_params() -> PlantParams {
    let mut p = PlantParams::default();
    p.pump.inlet_cd_area_m2 = 0.0;
    p.pump.outlet_cd_area_m2 = 0.0;
    p.breathe_in.cd_area_m2 = 0.0;
    p
}

/// Set chamber c to pressure `p_pa` at temperature `t_k` (mass and internal energy).
fn set_chamber(engine: &Engine, y: &mut [f64], p_pa: f64, t_k: f64) {
    let prm = engine.params();
    let (gamma, r, v) = (
        prm.gas.gamma_c,
        prm.gas.r_j_per_kg_k,
        prm.combustion_chamber.volume_m3,
    );
    let c = engine.layout().c;
    y[c] = p_pa * v / (r * t_k);
    y[c + 1] = p_pa * v / (gamma - 1.0);
}

// ---------------------------------------------------------------------------------------------
// 1. Every valve shut, no combustion.
// ---------------------------------------------------------------------------------------------

/// Release the piston from `V_e,rlx + dv` (only `V_e` edited: the gases keep their mass and
/// internal energy, so `P_e` falls and `P_p` rises at the release) and let it ring for 0.2 s.
fn closed_ringing(dv_m3: f64, method: Method, rtol: f64) -> (Run, f64, usize) {
    let mut run = Run::start(
        closed_device_params(),
        Configuration::Device,
        Inputs::default(),
        options(method, rtol),
        |e, y| {
            y[e.layout().piston.unwrap()] = e.params().piston.relaxed_volume_m3 + dv_m3;
        },
    );
    let piston = LiquidPiston {
        params: run.plant.engine().params().piston.clone(),
    };
    let i = run.plant.engine().layout().piston.unwrap();
    // The piston's initial mechanical energy: at rest, all of it in the diaphragms.
    let mechanical_j = piston.kinetic_energy_j(run.plant.initial_state()[i + 1])
        + piston.spring_energy_j(run.plant.initial_state()[i]);
    let mut reversals = 0;
    let mut last_rate = 0.0f64;
    run.run_to(0.2, |p| {
        let rate = p.state()[i + 1];
        if rate * last_rate < 0.0 {
            reversals += 1;
        }
        if rate != 0.0 {
            last_rate = rate;
        }
    });
    (run, mechanical_j, reversals)
}

#[test]
fn closed_device_conserves_mass_and_energy_to_the_integration_tolerance() {
    // 20 cm^3 rings between the stops; 60 cm^3 drives the piston onto V_e,min on its first
    // return, so the impact loss is a term of the balance.
    for (dv, hits_stop) in [(20e-6, false), (60e-6, true)] {
        for method in Method::ALL {
            let mut residuals = Vec::new();
            // Four decades of tolerance: a residual can be small at a loose tolerance by
            // cancellation, so the fall is asserted over a range wide enough to see the trend.
            for rtol in [1e-5, 1e-9] {
                let (run, mechanical_j, reversals) = closed_ringing(dv, method, rtol);
                let b = run.balance();
                let tag = format!("dV {dv:e} m^3, {method}, rtol {rtol:e}");
                assert!(
                    reversals >= 6,
                    "{tag}: the piston should ring, {reversals} reversals"
                );
                assert!(
                    b.energy.piston_damping_j > mechanical_j,
                    "{tag}: it rings down through its damping"
                );
                // Nothing crosses a boundary: every flow is exactly zero.
                assert_eq!(b.mass.supply_in_kg, 0.0, "{tag}");
                assert_eq!(b.mass.atmosphere_in_kg, 0.0, "{tag}");
                assert_eq!(b.mass.reservoir_out_kg, 0.0, "{tag}");
                assert!(b.mass.relative < 1e-12, "{tag}: mass {:e}", b.mass.relative);
                let impacts = run
                    .transitions_of(Part::Piston)
                    .filter(|(_, tr, _)| tr.impact_velocity.is_some())
                    .count();
                assert_eq!(impacts > 0, hits_stop, "{tag}: piston impacts {impacts}");
                assert_eq!(b.energy.impact_losses_j > 0.0, hits_stop, "{tag}");
                // The valves stay shut (no boundary work either).
                assert_eq!(
                    run.transitions_of(Part::CombustionValve).count(),
                    0,
                    "{tag}"
                );
                assert_eq!(run.transitions_of(Part::ExhaustValve).count(), 0, "{tag}");
                let r = b.energy.residual_j / mechanical_j;
                // Global error at the tolerance: the residual sums the errors of gas internal
                // energies some 20 times larger than the piston's energy (U_p ~ 35 J).
                assert!(
                    r.abs() < 100.0 * rtol,
                    "{tag}: energy residual {:e} J = {r:e} E_mech",
                    b.energy.residual_j
                );
                println!(
                    "{tag}: mass {:.1e}, energy residual {:.2e} J = {r:.2e} E_mech ({mechanical_j:.3} J), impacts {:.3} J",
                    b.mass.relative, b.energy.residual_j, b.energy.impact_losses_j
                );
                residuals.push(r.abs());
            }
            assert!(
                residuals[1] < residuals[0] / 100.0,
                "dV {dv:e}, {method}: residual must shrink with rtol: {residuals:?}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 2. A stroke driven by a spark, everything running.
// ---------------------------------------------------------------------------------------------

#[test]
fn spark_driven_stroke_closes_both_balances() {
    let (t_spark, t_exhaust, exhaust_s, t_end) = (0.040, 0.050, 0.015, 0.080);
    let mut delivered = Vec::new();
    for method in Method::ALL {
        let mut run = Run::start(
            PlantParams::default(),
            Configuration::Device,
            injector_open(),
            options(method, 1e-8),
            |_, _| {},
        );
        run.run_to(t_spark, |_| {});
        run.apply(Some(Inputs::default()), true);
        run.run_to(t_exhaust, |_| {});
        run.apply(
            Some(Inputs {
                exhaust_solenoid_on: true,
                ..Inputs::default()
            }),
            false,
        );
        run.run_to(t_exhaust + exhaust_s, |_| {});
        run.apply(Some(Inputs::default()), false);
        run.run_to(t_end, |_| {});
        let b = run.balance();
        let tag = format!("{method}");

        // The charge of the default basis is the mixture injected since t = 0.
        let spark = run.sparks[0];
        let a = run.plant.engine().layout().accumulators;
        // (The supply integral is frozen after the injection, up to the round-off of Rodas4's
        // linear solves.)
        assert!(
            (spark.charge_kg / b.mass.supply_in_kg - 1.0).abs() < 1e-14,
            "{tag}: {spark:?}"
        );
        assert!(
            (run.plant.state()[a + acc::SUPPLY_MASS] / spark.charge_kg - 1.0).abs() < 1e-14,
            "{tag}"
        );
        assert!(
            spark.charge_energy_j > 50.0,
            "{tag}: E_c {}",
            spark.charge_energy_j
        );

        assert!(b.mass.relative < 1e-10, "{tag}: mass {:?}", b.mass);
        let r = b.energy.residual_j / b.energy.fuel_energy_j;
        assert!(
            r.abs() < 1e-6,
            "{tag}: first-law residual {:e} J = {r:e} of the fuel energy",
            b.energy.residual_j
        );
        assert!(
            b.mass.reservoir_out_kg > 0.0,
            "{tag}: the pump delivers nothing"
        );
        assert!(
            b.energy.heat_released_j > 0.5 * b.energy.fuel_energy_j,
            "{tag}: {:?}",
            b.energy
        );
        assert!(b.energy.heat_released_j <= b.energy.fuel_energy_j, "{tag}");

        // The combustion valve stays latched through the injection and lifts off after the
        // spark, when its net opening force turns positive.
        let lift_offs: Vec<_> = run
            .transitions_of(Part::CombustionValve)
            .filter(|(_, tr, _)| (tr.from, tr.to) == (Contact::Lower, Contact::Free))
            .collect();
        assert!(!lift_offs.is_empty(), "{tag}: no lift-off");
        let (t_lift, tr, y_lift) = lift_offs[0];
        assert_eq!(tr.label(), "lift_off");
        assert!(
            *t_lift > t_spark,
            "{tag}: lift-off at {t_lift} before the spark"
        );
        let ev = run.plant.engine().evaluate(y_lift).unwrap();
        let latch = run.plant.engine().params().combustion_valve.latch_force_n;
        let area = std::f64::consts::PI
            * run
                .plant
                .engine()
                .params()
                .combustion_valve
                .head_radius_m
                .powi(2);
        let excess = (ev.pc_pa - ev.pe_pa) * area - latch;
        assert!(
            excess.abs() < 1e-6 * latch,
            "{tag}: lift-off {excess:e} N off the threshold"
        );
        // The exhaust valve lifts only while its solenoid is on.
        let ex = run
            .transitions_of(Part::ExhaustValve)
            .find(|(_, tr, _)| tr.label() == "lift_off")
            .expect("exhaust opens");
        assert!(
            ex.0 >= t_exhaust && ex.0 < t_exhaust + exhaust_s,
            "{tag}: exhaust lift-off at {}",
            ex.0
        );
        println!(
            "{tag}: E_c {:.3} J, residual {:.2e} J = {r:.2e} of it, mass {:.1e}, reservoir {:.4e} kg, lift-off {t_lift:.6} s, steps {}",
            b.energy.fuel_energy_j, b.energy.residual_j, b.mass.relative, b.mass.reservoir_out_kg, run.plant.stats().solver.steps
        );
        delivered.push(b.mass.reservoir_out_kg);
    }
    // The two methods integrate the same stroke.
    assert!(
        (delivered[0] / delivered[1] - 1.0).abs() < 1e-5,
        "{delivered:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// 3. The chamber alone, filled through the choked injector.
// ---------------------------------------------------------------------------------------------

#[test]
fn choked_injection_raises_chamber_pressure_at_the_closed_form_rate() {
    let prm = PlantParams::default();
    let (g, r) = (prm.gas.gamma_c, prm.gas.r_j_per_kg_k);
    let gs = prm.gas.gamma_supply;
    let (ps, ts, vc, cda) = (
        prm.supply.pressure_pa,
        prm.supply.temperature_k,
        prm.combustion_chamber.volume_m3,
        prm.injector.cd_area_m2,
    );
    // (8), (10) with the supply's gas, written out here rather than taken from the crate.
    let c1 = (gs / r * (2.0 / (gs + 1.0)).powf((gs + 1.0) / (gs - 1.0))).sqrt();
    let critical = (2.0 / (gs + 1.0)).powf(gs / (gs - 1.0));
    let choked_rate = g * r * ts * cda * c1 * ps / (ts.sqrt() * vc);
    // The subsonic branch of (7), for the states past choking.
    let c2 = (2.0 * gs / (r * (gs - 1.0))).sqrt();
    let subsonic_rate = |pc: f64| {
        let x = pc / ps;
        g * r * ts * cda * c2 * ps / ts.sqrt()
            * x.powf(1.0 / gs)
            * (1.0 - x.powf((gs - 1.0) / gs)).sqrt()
            / vc
    };

    let mut run = Run::start(
        prm.clone(),
        Configuration::Chamber,
        injector_open(),
        options(Method::Rodas4, 1e-10),
        |_, _| {},
    );
    let i_u = run.plant.engine().layout().c + 1;
    // dP_c/dt at the state y, from the engine alone: P_c is linear in the chamber's internal
    // energy, so a central difference of evaluate() along the right-hand side is exact for any
    // step; a wide one (5 % of U_c) keeps the round-off of forming y +- h f near 1e-15.
    let rate_at = |engine: &Engine, y: &[f64]| {
        let mut f = vec![0.0; y.len()];
        engine.derivatives(0.0, y, &mut f).unwrap();
        let h = 0.05 * y[i_u] / f[i_u];
        let shifted = |s: f64| {
            let z: Vec<f64> = y.iter().zip(&f).map(|(y, f)| y + s * h * f).collect();
            engine.evaluate(&z).unwrap().pc_pa
        };
        (shifted(1.0) - shifted(-1.0)) / (2.0 * h)
    };
    let mut choked_states = 0;
    let mut subsonic_states = 0;
    let mut samples = Vec::new();
    for k in 1..=30 {
        let t = k as f64 * 1e-3;
        run.run_to(t, |_| {});
        let pc = run
            .plant
            .engine()
            .evaluate(run.plant.state())
            .unwrap()
            .pc_pa;
        let rate = rate_at(run.plant.engine(), run.plant.state());
        let band_edge = ps * (1.0 - prm.flow.regularisation_band);
        if pc <= critical * ps {
            assert!(
                (rate / choked_rate - 1.0).abs() < 1e-12,
                "t {t}: P_c {pc}: {rate} vs {choked_rate}"
            );
            choked_states += 1;
            samples.push((t, pc));
        } else if pc < band_edge {
            let exact = subsonic_rate(pc);
            assert!(
                (rate / exact - 1.0).abs() < 1e-12,
                "t {t}: P_c {pc}: {rate} vs subsonic {exact}"
            );
            assert!(rate < choked_rate);
            subsonic_states += 1;
        }
    }
    println!(
        "choked dP_c/dt = {choked_rate:.6e} Pa/s up to {:.0} Pa",
        critical * ps
    );
    assert!(
        choked_states >= 10 && subsonic_states >= 5,
        "{choked_states} choked, {subsonic_states} subsonic"
    );
    // The same rate from the integrated trajectory, as finite differences.
    let (t0, p0) = samples[0];
    for &(t, p) in &samples[1..] {
        let fd = (p - p0) / (t - t0);
        assert!(
            (fd / choked_rate - 1.0).abs() < 1e-6,
            "[{t0}, {t}]: {fd} vs {choked_rate}"
        );
    }
    // Independently of the chamber's temperature: a hot chamber at the same pressure fills at
    // the same rate while choked.
    let mut y = run.plant.initial_state().to_vec();
    set_chamber(run.plant.engine(), &mut y, 2.5e5, 1500.0);
    let rate = rate_at(run.plant.engine(), &y);
    assert!(
        (rate / choked_rate - 1.0).abs() < 1e-12,
        "hot chamber: {rate} vs {choked_rate}"
    );
}

// ---------------------------------------------------------------------------------------------
// 4. Lift-off of the combustion valve.
// ---------------------------------------------------------------------------------------------

#[test]
fn combustion_valve_lifts_off_exactly_at_the_latch_threshold() {
    for em_force_n in [0.0, 15.0] {
        let mut prm = PlantParams::default();
        prm.combustion_valve.em_force_n = em_force_n;
        let v = &prm.combustion_valve;
        let area = std::f64::consts::PI * v.head_radius_m.powi(2);
        // In the open-chamber test the valve discharges to the atmosphere: P_e = P_atm.
        let threshold = prm.ambient.pressure_pa + (v.latch_force_n + em_force_n) / area;
        for (factor, held_shut, lifts) in [
            (1.0 - 1e-9, false, false),
            (1.0 + 1e-9, false, true),
            (1.0 + 1e-3, true, false),
        ] {
            let mut engine = Engine::new(prm.clone(), Configuration::OpenChamber).unwrap();
            let mut y = engine.initial_state();
            set_chamber(&engine, &mut y, factor * threshold, 900.0);
            let pc = engine.evaluate(&y).unwrap().pc_pa;
            assert!((pc / (factor * threshold) - 1.0).abs() < 1e-14);
            engine.set_inputs(Inputs {
                combustion_valve_held_shut: held_shut,
                ..Inputs::default()
            });
            let settled = engine.settle(&mut y).unwrap();
            let tag =
                format!("F_EM {em_force_n} N, P_c = {factor} threshold, held shut {held_shut}");
            let want = if lifts { Contact::Free } else { Contact::Lower };
            assert_eq!(engine.contact(Part::CombustionValve), want, "{tag}");
            assert_eq!(settled.len(), lifts as usize, "{tag}: {settled:?}");
            if lifts {
                assert_eq!(settled[0].label(), "lift_off");
                let i = engine.layout().combustion_valve.unwrap();
                assert_eq!(
                    (y[i], y[i + 1]),
                    (0.0, 0.0),
                    "lifts off from rest on its seat"
                );
            }
        }
    }
}

#[test]
fn filling_chamber_lifts_the_valve_at_the_instant_it_crosses_the_threshold() {
    // A weaker latch, so that the injection alone opens the valve (P_s > threshold).
    let mut prm = PlantParams::default();
    prm.combustion_valve.latch_force_n = 40.0;
    prm.combustion_valve.em_force_n = 15.0;
    let area = std::f64::consts::PI * prm.combustion_valve.head_radius_m.powi(2);
    let threshold = prm.ambient.pressure_pa + 55.0 / area;
    assert!(threshold < 0.95 * prm.supply.pressure_pa);
    let mut run = Run::start(
        prm,
        Configuration::OpenChamber,
        injector_open(),
        options(Method::Rodas4, 1e-9),
        |_, _| {},
    );
    let mut below_until_lift = true;
    let mut lifted = false;
    run.run_to(0.040, |p| {
        if p.engine().contact(Part::CombustionValve) == Contact::Lower && !lifted {
            let pc = p.evaluation().pc_pa;
            below_until_lift &= pc <= threshold * (1.0 + 1e-9);
        } else {
            lifted = true;
        }
    });
    assert!(
        below_until_lift,
        "a step passed the threshold with the valve still seated"
    );
    let (t, tr, y) = run
        .transitions_of(Part::CombustionValve)
        .next()
        .expect("the valve lifts off")
        .clone();
    assert_eq!((tr.from, tr.to), (Contact::Lower, Contact::Free));
    let pc = run.plant.engine().evaluate(&y).unwrap().pc_pa;
    println!(
        "lift-off at t = {t:.9} s, P_c / threshold - 1 = {:.1e}",
        pc / threshold - 1.0
    );
    assert!(
        (pc / threshold - 1.0).abs() < 1e-9,
        "lift-off at t = {t} with P_c {pc} vs {threshold}"
    );
}

// ---------------------------------------------------------------------------------------------
// 5. State names.
// ---------------------------------------------------------------------------------------------

/// The unit suffix of a state name, the longest of those allowed.
fn unit_of(name: &str) -> Option<&'static str> {
    ["_m3_per_s", "_m_per_s", "_kg", "_j", "_w", "_m3", "_m"]
        .into_iter()
        .find(|u| name.ends_with(u))
}

#[test]
fn every_state_has_a_unique_name_with_its_unit() {
    for configuration in [
        Configuration::Chamber,
        Configuration::OpenChamber,
        Configuration::Device,
    ] {
        let mut engine = Engine::new(PlantParams::default(), configuration).unwrap();
        let y = engine.initial_state();
        let l = engine.layout().clone();
        let tag = format!("{configuration:?}");
        assert_eq!(l.names.len(), engine.dimension(), "{tag}");
        assert_eq!(l.scales.len(), engine.dimension(), "{tag}");
        assert_eq!(y.len(), engine.dimension(), "{tag}");
        let names: Vec<&str> = (0..engine.dimension())
            .map(|i| engine.state_name(i))
            .collect();
        assert_eq!(names, l.names, "{tag}");
        for (i, n) in names.iter().enumerate() {
            assert!(
                !n.is_empty() && unit_of(n).is_some_and(|u| n.len() > u.len()),
                "{tag}: state {i} '{n}'"
            );
            assert_eq!(
                names.iter().filter(|m| *m == n).count(),
                1,
                "{tag}: '{n}' twice"
            );
            assert!(
                l.scales[i] > 0.0 && l.scales[i].is_finite(),
                "{tag}: scale of {n}"
            );
        }
        // Each quantity carries the unit of what sits at its index.
        let unit = |i: usize| unit_of(names[i]).unwrap();
        let mut expect = vec![(l.c, "_kg"), (l.c + 1, "_j"), (l.q, "_j"), (l.q + 1, "_w")];
        for (pair, pos, vel) in [
            (l.combustion_valve, "_m", "_m_per_s"),
            (l.e, "_kg", "_j"),
            (l.p, "_kg", "_j"),
            (l.piston, "_m3", "_m3_per_s"),
            (l.exhaust_valve, "_m", "_m_per_s"),
        ] {
            if let Some(i) = pair {
                expect.extend([(i, pos), (i + 1, vel)]);
            }
        }
        for k in 0..acc::COUNT {
            let mass = matches!(
                k,
                acc::SUPPLY_MASS | acc::ATMOSPHERE_MASS | acc::RESERVOIR_MASS
            );
            expect.push((l.accumulators + k, if mass { "_kg" } else { "_j" }));
        }
        assert_eq!(
            expect.len(),
            engine.dimension(),
            "{tag}: every state is accounted for"
        );
        for (i, u) in expect {
            assert_eq!(unit(i), u, "{tag}: state {i} '{}'", names[i]);
        }
        // Second-order pairs: the rate is named after its position, and is its derivative.
        for i in [Some(l.q), l.combustion_valve, l.piston, l.exhaust_valve]
            .into_iter()
            .flatten()
        {
            let (pos, vel) = (names[i], names[i + 1]);
            let stem = pos.strip_suffix(unit(i)).unwrap();
            assert!(
                vel.starts_with(&format!("{stem}_dot_")),
                "{tag}: '{vel}' is not the rate of '{pos}'"
            );
        }
        // The event functions and the outputs are named too.
        let events: Vec<&str> = (0..engine.event_count())
            .map(|i| engine.event_name(i))
            .collect();
        for e in &events {
            assert!(
                !e.is_empty() && *e != "?" && events.iter().filter(|f| *f == e).count() == 1,
                "{tag}: {events:?}"
            );
        }
        let outputs = engine.output_names();
        for o in outputs {
            assert!(
                outputs.iter().filter(|p| *p == o).count() == 1,
                "{tag}: {outputs:?}"
            );
        }
    }
    // The piston's rate is the derivative of its volume (units agree in the right-hand side).
    let mut engine = Engine::new(closed_device_params(), Configuration::Device).unwrap();
    let mut y = engine.initial_state();
    let i = engine.layout().piston.unwrap();
    y[i + 1] = 3e-3;
    engine.settle(&mut y).unwrap();
    let mut f = vec![0.0; y.len()];
    engine.derivatives(0.0, &y, &mut f).unwrap();
    assert_eq!(f[i], y[i + 1]);
}

// ---------------------------------------------------------------------------------------------
// 6. The open-chamber test (figure 6).
// ---------------------------------------------------------------------------------------------

#[test]
fn open_chamber_combustion_reproduces_the_papers_charge_energy() {
    let mut prm = PlantParams::default();
    prm.combustion.charge_basis = ChargeBasis::ChamberMass;
    let dh = prm.combustion.heating_value_j_per_kg;
    let mut run = Run::start(
        prm,
        Configuration::OpenChamber,
        injector_open(),
        options(Method::Rodas4, 1e-8),
        |_, _| {},
    );
    run.run_to(0.040, |_| {});
    assert_eq!(
        run.plant.engine().contact(Part::CombustionValve),
        Contact::Lower,
        "latched through the injection"
    );
    run.apply(Some(Inputs::default()), true);
    let spark = run.sparks[0];
    // `E_c = dH_r m_c(t_s)`: all the gas in the chamber.
    assert_eq!(spark.charge_kg, spark.chamber_mass_kg);
    assert_eq!(
        spark.charge_kg,
        run.plant.state()[run.plant.engine().layout().c]
    );
    assert!((spark.charge_energy_j / (dh * spark.charge_kg) - 1.0).abs() < 1e-15);
    assert!(
        (spark.charge_energy_j / 130.2 - 1.0).abs() < 0.02,
        "E_c {} J vs the paper's 130.2 J",
        spark.charge_energy_j
    );

    println!(
        "E_c {:.3} J from m_c(t_s) = {:.4e} kg",
        spark.charge_energy_j, spark.charge_kg
    );
    // The combustion then opens the valve and the chamber discharges; both balances close.
    run.run_to(0.060, |_| {});
    assert!(run
        .transitions_of(Part::CombustionValve)
        .any(|(t, tr, _)| *t > 0.040 && tr.label() == "lift_off"));
    let b = run.balance();
    assert!(b.mass.relative < 1e-10, "{:?}", b.mass);
    assert!(
        (b.energy.residual_j / b.energy.fuel_energy_j).abs() < 1e-6,
        "{:?}",
        b.energy
    );
    println!(
        "effective heat release {:.2} J, residual {:.2e} J",
        b.energy.heat_released_j, b.energy.residual_j
    );
    // Charge leaving unburned releases nothing: the effective heat release is below E_c.
    assert!(
        b.energy.heat_released_j < spark.charge_energy_j
            && b.energy.heat_released_j > 0.5 * spark.charge_energy_j
    );
}

// ---------------------------------------------------------------------------------------------
// A defect found while writing these tests (impact losses were not a state); fixed.
// ---------------------------------------------------------------------------------------------

#[test]
fn balance_over_a_window_counts_only_its_own_impacts() {
    let mut run = Run::start(
        closed_device_params(),
        Configuration::Device,
        Inputs::default(),
        options(Method::Rodas4, 1e-9),
        |e, y| {
            y[e.layout().piston.unwrap()] = e.params().piston.relaxed_volume_m3 + 60e-6;
        },
    );
    run.run_to(0.1, |_| {});
    // The piston hit V_e,min on its first return stroke, before the window starts.
    let (t_impact, tr, _) = run
        .transitions_of(Part::Piston)
        .next()
        .expect("an impact")
        .clone();
    assert!(
        t_impact < 0.1 && tr.impact_loss_j > 1.0,
        "{t_impact} {tr:?}"
    );
    let y_mid = run.plant.state().to_vec();
    run.run_to(0.2, |_| {});
    assert_eq!(
        run.transitions_of(Part::Piston).count(),
        1,
        "no impact inside the window"
    );
    let whole = run.balance();
    assert!(whole.energy.residual_j.abs() < 1e-6, "{:?}", whole.energy);
    let window = run.plant.engine().balance(&y_mid, run.plant.state(), 0.0);
    assert!(
        window.energy.residual_j.abs() < 1e-6,
        "window [0.1, 0.2] s: residual {:e} J, impact losses booked {:e} J although none happened in it",
        window.energy.residual_j,
        window.energy.impact_losses_j
    );
}
