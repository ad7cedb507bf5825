//! The liquid piston released from a displaced position, with every valve shut.
//!
//! Two experiments, each from `V_e = V_e,rlx + 20 cm^3` at rest:
//!
//! 1. **The piston alone**, (23) with equal constant pressures on both faces and no end stops:
//!    the linear oscillator of the closed forms, ringing at `sqrt(k/M) sqrt(1 - zeta^2)` with a
//!    half-period decay (the overshoot of a step) of `exp(-zeta pi / sqrt(1 - zeta^2))`.
//! 2. **The assembled device**, with the pump's check valves and the breathe-in valve at zero
//!    area, so that the expansion and pump chambers are closed volumes; both gases start at
//!    `P_atm`, `T_atm` at the displaced position, so that at the release only the diaphragms
//!    pull, as in experiment 1.
//!
//! Each prints the ringing frequency and the overshoot measured from its trajectory next to
//! the closed form. Run with `cargo run -p flpec-model --release --example free_oscillation`.

use std::error::Error;
use std::f64::consts::PI;

use flpec_model::engine::{Configuration, Engine};
use flpec_model::mechanics::LiquidPiston;
use flpec_model::params::PlantParams;
use flpec_model::Plant;
use flpec_ode::{Direction, Method, NonPhysical, Options, Solver, StepOutcome, System};

/// Equation (23) alone: `M V_e'' = (P - P) A^2 - k (V_e - V_e,rlx) - b V_e'`, without end stops.
/// State `[ve_m3, ve_dot_m3_per_s]`; one event function, `V_e'`, whose zeros are the extrema.
struct IsolatedPiston {
    piston: LiquidPiston,
    /// The pressure on both faces [Pa].
    pressure_pa: f64,
}

impl System for IsolatedPiston {
    fn dimension(&self) -> usize {
        2
    }
    fn state_name(&self, i: usize) -> &str {
        ["ve_m3", "ve_dot_m3_per_s"][i]
    }
    fn absolute_tolerance_scale(&self, i: usize) -> f64 {
        [1e-4, 1e-2][i]
    }
    fn derivatives(&self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        dydt[0] = y[1];
        dydt[1] = self
            .piston
            .volume_acceleration(y[0], y[1], self.pressure_pa, self.pressure_pa);
        Ok(())
    }
    fn event_count(&self) -> usize {
        1
    }
    fn event_name(&self, _i: usize) -> &str {
        "extremum"
    }
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Either
    }
    fn events(&self, _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[1];
    }
}

/// Ringing frequency [Hz] and overshoot [-] from the extrema `(t, V_e)` of a decaying
/// oscillation, the release (`t = 0`) first. With `x_n - x_eq = d (-r)^n`, the overshoot `r`
/// is `(x_2 - x_1) / (x_0 - x_1)` whatever the equilibrium `x_eq`.
fn measure(extrema: &[(f64, f64)]) -> (f64, f64) {
    let n = extrema.len() - 1;
    let period = 2.0 * (extrema[n].0 - extrema[0].0) / n as f64;
    let (x0, x1, x2) = (extrema[0].1, extrema[1].1, extrema[2].1);
    (1.0 / period, (x2 - x1) / (x0 - x1))
}

fn closed_forms(stiffness_n_per_m: f64, mass_kg: f64, damping_n_s_per_m: f64) -> (f64, f64) {
    let zeta = damping_n_s_per_m / (2.0 * (stiffness_n_per_m * mass_kg).sqrt());
    let frequency_hz =
        (stiffness_n_per_m / mass_kg).sqrt() * (1.0 - zeta * zeta).sqrt() / (2.0 * PI);
    (
        frequency_hz,
        (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp(),
    )
}

fn main() -> Result<(), Box<dyn Error>> {
    let mut params = PlantParams::default();
    params.pump.inlet_cd_area_m2 = 0.0;
    params.pump.outlet_cd_area_m2 = 0.0;
    params.breathe_in.cd_area_m2 = 0.0;
    let piston = LiquidPiston {
        params: params.piston.clone(),
    };
    let pp = &params.piston;
    let displacement_m3 = 20e-6;
    let v0 = pp.relaxed_volume_m3 + displacement_m3;
    let options = Options {
        method: Method::DormandPrince5,
        rtol: 1e-10,
        atol: 1e-13,
        ..Options::default()
    };
    let (patm, tatm) = (params.ambient.pressure_pa, params.ambient.temperature_k);

    // 1. The piston alone: every extremum located as an event.
    let alone = IsolatedPiston {
        piston: piston.clone(),
        pressure_pa: patm,
    };
    let mut solver = Solver::new(&alone, options.clone(), 0.0, &[v0, 0.0])?;
    solver.set_stop_time(0.2)?;
    let mut alone_extrema = vec![(0.0, v0)];
    loop {
        match solver.step(&alone)? {
            StepOutcome::Event => alone_extrema.push((solver.t(), solver.y()[0])),
            StepOutcome::StopTime => break,
            StepOutcome::Stepped => {}
        }
    }

    // 2. The assembled device, its gases at P_atm, T_atm at the displaced position.
    let mut engine = Engine::new(params.clone(), Configuration::Device)?;
    let mut y = engine.initial_state();
    let l = engine.layout().clone();
    let (piston_i, e, p) = (
        l.piston.ok_or("no piston")?,
        l.e.ok_or("no e")?,
        l.p.ok_or("no p")?,
    );
    y[piston_i] = v0;
    for (i, gamma, volume) in [
        (e, params.gas.gamma_e, v0),
        (p, params.gas.gamma_p, engine.pump_volume_m3(v0)),
    ] {
        y[i] = patm * volume / (params.gas.r_j_per_kg_k * tatm);
        y[i + 1] = patm * volume / (gamma - 1.0);
    }
    let mut plant = Plant::from_state(engine, y, options)?;
    plant.set_horizon(0.2)?;
    // V_e sampled every 2 us from the plant; an extremum where V_e' changes sign, refined by the
    // parabola through the three samples around it.
    let dt = 2e-6;
    let mut device_extrema = vec![(0.0, v0)];
    let mut last: [(f64, f64); 2] = [(0.0, v0), (0.0, v0)];
    let mut rate_before = 0.0f64;
    for k in 1..=100_000u32 {
        let t = (f64::from(k) * dt).min(0.2);
        plant.advance_to(t)?;
        let ev = plant.evaluation();
        let (v, rate) = (ev.ve_m3, ev.ve_rate_m3_per_s);
        if rate * rate_before < 0.0 && k >= 2 {
            let [(t0, v_0), (t1, v_1)] = last;
            let (t2, v_2) = (t, v);
            // Vertex of the parabola through the three points (equal spacing `dt`).
            let denom = v_0 - 2.0 * v_1 + v_2;
            let s = if denom != 0.0 {
                0.5 * (v_0 - v_2) / denom
            } else {
                0.0
            };
            let tv = t1 + s * (t2 - t0) / 2.0;
            let vv = v_1 - 0.25 * (v_0 - v_2) * s;
            device_extrema.push((tv, vv));
        }
        if rate != 0.0 {
            rate_before = rate;
        }
        last = [last[1], (t, v)];
    }
    let engine = plant.engine();

    // The device's closed form: (23) linearised about its static equilibrium V*, where the
    // adiabatic gas springs P_j (V_j0 / V_j)^gamma_j add gamma_j P_j A^2 / V_j to k.
    let a2 = pp.area_m2 * pp.area_m2;
    let vp0 = engine.pump_volume_m3(v0);
    let (ge, gp) = (params.gas.gamma_e, params.gas.gamma_p);
    let pe = |v: f64| patm * (v0 / v).powf(ge);
    let pump = |v: f64| patm * (vp0 / engine.pump_volume_m3(v)).powf(gp);
    let gas_stiffness = |v: f64| ge * pe(v) * a2 / v + gp * pump(v) * a2 / engine.pump_volume_m3(v);
    let mut v_eq = v0;
    for _ in 0..50 {
        let force =
            (pe(v_eq) - pump(v_eq)) * a2 - pp.stiffness_n_per_m * (v_eq - pp.relaxed_volume_m3);
        v_eq += force / (gas_stiffness(v_eq) + pp.stiffness_n_per_m);
    }
    let k_gas = gas_stiffness(v_eq);
    let b = piston.damping_n_s_per_m();

    let (f_alone, r_alone) = measure(&alone_extrema);
    let (f_device, r_device) = measure(&device_extrema);
    let (f_alone_cf, r_alone_cf) = closed_forms(pp.stiffness_n_per_m, pp.mass_kg, b);
    let (f_device_cf, r_device_cf) = closed_forms(pp.stiffness_n_per_m + k_gas, pp.mass_kg, b);
    println!("Liquid piston released at rest from V_e = V_e,rlx + {:.0} cm^3 (M = {} kg, k = {} N/m, zeta = {}, b = {:.3} N s/m)",
        displacement_m3 * 1e6, pp.mass_kg, pp.stiffness_n_per_m, pp.damping_ratio, b);
    println!();
    println!(
        "{:<44} {:>12} {:>12} {:>12} {:>12}",
        "", "measured", "closed form", "measured", "closed form"
    );
    println!(
        "{:<44} {:>12} {:>12} {:>12} {:>12}",
        "", "f [Hz]", "f [Hz]", "overshoot", "overshoot"
    );
    println!(
        "{:<44} {:>12.6} {:>12.6} {:>12.6} {:>12.6}",
        "piston alone, P_e = P_p = P_atm, no stops", f_alone, f_alone_cf, r_alone, r_alone_cf
    );
    println!(
        "{:<44} {:>12.4} {:>12.4} {:>12.4} {:>12.4}",
        "assembled device, closed gas springs", f_device, f_device_cf, r_device, r_device_cf
    );
    println!();
    println!("piston alone: sqrt(k/M) sqrt(1 - zeta^2) / 2 pi = {f_alone_cf:.6} Hz, exp(-zeta pi / sqrt(1 - zeta^2)) = {r_alone_cf:.6}");
    println!(
        "device: equilibrium V* = {:.3} cm^3 (not V_e,rlx); the gas springs add gamma P A^2 / V = {:.0} N/m (expansion) + {:.0} N/m (pump) to k = {} N/m",
        v_eq * 1e6,
        ge * pe(v_eq) * a2 / v_eq,
        gp * pump(v_eq) * a2 / engine.pump_volume_m3(v_eq),
        pp.stiffness_n_per_m
    );
    println!(
        "The assembled device rings {:.1} times faster because the closed expansion and pump chambers are gas springs in \
         parallel with the diaphragms: k_eff = {:.0} N/m against the same mass, and with the same damper b the damping \
         ratio falls to {:.3}, so it overshoots more.",
        f_device / f_alone,
        pp.stiffness_n_per_m + k_gas,
        b / (2.0 * ((pp.stiffness_n_per_m + k_gas) * pp.mass_kg).sqrt())
    );
    println!(
        "({} extrema of the piston alone, {} of the device, over 0.2 s; Dormand-Prince, rtol 1e-10.)",
        alone_extrema.len(),
        device_extrema.len()
    );
    Ok(())
}
