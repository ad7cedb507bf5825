//! The analytic Jacobian `df/dy` of the engine's right-hand side, as coded in
//! [`Engine::evaluate`] and `Engine::rates`.
//!
//! Every derived quantity (pressure, temperature, flow, force, ...) is carried with its
//! gradient over the dynamic states (those before the accumulators: nothing depends on an
//! accumulator, so their columns are zero), and the rows are assembled by the chain rule. Each
//! branch of the model is differentiated where the state is, with the branch chosen by the same
//! tests as the right-hand side (one-sided at the switches): the orifice law's choked, subsonic,
//! regularised and zero branches ([`crate::flow::FlowLaw::mass_flow_derivative`]), the flow
//! direction of the two-way flows and of their enthalpy, the valve areas' `max(0)` and `min()`,
//! the outflow factor `min(1, m_c / m_c(t_s))`. A part at a stop has zero rows for its position
//! and velocity, and its velocity enters nothing (it is read as 0).

use flpec_ode::NonPhysical;
use std::f64::consts::PI;

use super::layout::acc;
use super::{Engine, Part};
use crate::gas::ControlVolume;
use crate::mechanics::Contact;

/// Most dynamic states of any configuration (the device has 14).
const MAX_DYNAMIC: usize = 16;

/// A gradient over the dynamic states.
#[derive(Clone, Copy)]
struct G([f64; MAX_DYNAMIC]);

impl G {
    const ZERO: G = G([0.0; MAX_DYNAMIC]);

    fn unit(i: usize, v: f64) -> G {
        let mut g = G::ZERO;
        g.0[i] = v;
        g
    }

    /// `sum_k c_k g_k`.
    fn comb<const K: usize>(terms: [(f64, &G); K]) -> G {
        let mut out = G::ZERO;
        for (c, g) in terms {
            if c != 0.0 {
                for (o, x) in out.0.iter_mut().zip(&g.0) {
                    *o += c * x;
                }
            }
        }
        out
    }

    fn scaled(&self, c: f64) -> G {
        G::comb([(c, self)])
    }
}

/// A value and its gradient.
#[derive(Clone, Copy)]
struct V {
    v: f64,
    g: G,
}

impl V {
    fn constant(v: f64) -> V {
        V { v, g: G::ZERO }
    }
}

/// The geometric flow area's slope `d a / d x` of `min(2 pi r max(x, 0), pi (r^2 - r_s^2))`,
/// on the branch taken at `x`.
fn area_slope(head_radius_m: f64, stem_radius_m: f64, lift_m: f64) -> f64 {
    let linear = 2.0 * PI * head_radius_m * lift_m.max(0.0);
    let saturated = PI * (head_radius_m.powi(2) - stem_radius_m.powi(2));
    if lift_m > 0.0 && linear < saturated {
        2.0 * PI * head_radius_m
    } else {
        0.0
    }
}

impl Engine {
    /// `(P, T)` of a gas volume with state `(m, U)` at index `i` and volume `vol`.
    fn gas_gradients(cv: &ControlVolume, y: &[f64], i: usize, vol: &V, p: f64, t: f64) -> (V, V) {
        let m = y[i];
        let g = cv.gas.gamma;
        // P = (gamma - 1) U / V, T = U / (m cv).
        let mut gp = vol.g.scaled(-p / vol.v);
        gp.0[i + 1] += (g - 1.0) / vol.v;
        let mut gt = G::ZERO;
        gt.0[i] = -t / m;
        gt.0[i + 1] = 1.0 / (m * cv.gas.cv_j_per_kg_k());
        (V { v: p, g: gp }, V { v: t, g: gt })
    }

    /// The body of [`flpec_ode::System::jacobian`]: `jac[i * n + j] = df_i/dy_j`, row-major,
    /// every entry written (the accumulators' columns zero).
    pub(super) fn jacobian_row_major(
        &self,
        y: &[f64],
        jac: &mut [f64],
    ) -> Result<bool, NonPhysical> {
        let l = &self.layout;
        let n = l.dimension;
        let nd = l.accumulators;
        if nd > MAX_DYNAMIC {
            return Ok(false);
        }
        let ev = self.evaluate(y)?;
        let prm = &self.params;
        let (patm, tatm) = (prm.ambient.pressure_pa, prm.ambient.temperature_k);
        let (ps, ts) = (prm.supply.pressure_pa, prm.supply.temperature_k);
        let h_supply = self.mixture.enthalpy_j_per_kg(ts);
        let h_air = self.air.enthalpy_j_per_kg(tatm);
        let free = |c: Contact| c == Contact::Free;

        // One-way flow through `law` and its gradient.
        let flow = |law: &crate::flow::FlowLaw, area: &V, pu: &V, tu: &V, pd: &V| -> V {
            let v = law.mass_flow_kg_per_s(area.v, pu.v, tu.v, pd.v);
            let [da, dpu, dtu, dpd] = law.mass_flow_derivative(area.v, pu.v, tu.v, pd.v);
            V {
                v,
                g: G::comb([(da, &area.g), (dpu, &pu.g), (dtu, &tu.g), (dpd, &pd.g)]),
            }
        };
        let two_way = |law_a: &crate::flow::FlowLaw,
                       law_b: &crate::flow::FlowLaw,
                       area: &V,
                       (pa, ta): (&V, &V),
                       (pb, tb): (&V, &V)|
         -> V {
            if pa.v >= pb.v {
                flow(law_a, area, pa, ta, pb)
            } else {
                let f = flow(law_b, area, pb, tb, pa);
                V {
                    v: -f.v,
                    g: f.g.scaled(-1.0),
                }
            }
        };

        // Gas states.
        let vc = V::constant(prm.combustion_chamber.volume_m3);
        let (pc, tc) = Self::gas_gradients(&self.gas_c, y, l.c, &vc, ev.pc_pa, ev.tc_k);
        let (mut ve, mut ve_rate, mut vp) = (V::constant(0.0), V::constant(0.0), V::constant(0.0));
        if let Some(i) = l.piston {
            ve = V {
                v: ev.ve_m3,
                g: G::unit(i, 1.0),
            };
            ve_rate = if free(self.parts.contact(Part::Piston)) {
                V {
                    v: ev.ve_rate_m3_per_s,
                    g: G::unit(i + 1, 1.0),
                }
            } else {
                V::constant(0.0)
            };
            vp = V {
                v: ev.vp_m3,
                g: G::unit(i, -1.0),
            };
        }
        let (mut pe, mut te) = (V::constant(ev.pe_pa), V::constant(ev.te_k));
        if let Some(i) = l.e {
            (pe, te) = Self::gas_gradients(&self.gas_e, y, i, &ve, ev.pe_pa, ev.te_k);
        }
        let (mut pp, mut tp) = (V::constant(ev.pp_pa), V::constant(ev.tp_k));
        if let Some(i) = l.p {
            (pp, tp) = Self::gas_gradients(&self.gas_p, y, i, &vp, ev.pp_pa, ev.tp_k);
        }
        let (c_atm, c_tatm) = (V::constant(patm), V::constant(tatm));

        // Flows.
        let mdot_inj = if self.inputs.injector_open {
            flow(
                &self.law_supply,
                &V::constant(prm.injector.cd_area_m2),
                &V::constant(ps),
                &V::constant(ts),
                &pc,
            )
        } else {
            V::constant(0.0)
        };
        let mdot_1 = flow(
            &self.law_air,
            &V::constant(prm.breathe_in.cd_area_m2),
            &c_atm,
            &c_tatm,
            &pc,
        );
        let (mut mdot_2, mut hdot_2, mut xv_rate, mut f_cv) = (
            V::constant(0.0),
            V::constant(0.0),
            V::constant(0.0),
            V::constant(0.0),
        );
        if let Some(i) = l.combustion_valve {
            let p = &prm.combustion_valve;
            xv_rate = if free(self.parts.contact(Part::CombustionValve)) {
                V {
                    v: ev.xv_rate_m_per_s,
                    g: G::unit(i + 1, 1.0),
                }
            } else {
                V::constant(0.0)
            };
            let area = V {
                v: p.cd * self.combustion_valve.flow_area_m2(ev.xv_m),
                g: G::unit(
                    i,
                    p.cd * area_slope(p.head_radius_m, p.stem_radius_m, ev.xv_m),
                ),
            };
            let (law_down, cp_down) = if l.e.is_some() {
                (&self.law_e, self.gas_e.gas.cp_j_per_kg_k())
            } else {
                (&self.law_air, self.air.cp_j_per_kg_k())
            };
            mdot_2 = two_way(&self.law_c, law_down, &area, (&pc, &tc), (&pe, &te));
            let (cp, t) = if ev.mdot_2 >= 0.0 {
                (self.gas_c.gas.cp_j_per_kg_k(), &tc)
            } else {
                (cp_down, &te)
            };
            hdot_2 = V {
                v: ev.hdot_2_w,
                g: G::comb([(cp * t.v, &mdot_2.g), (cp * mdot_2.v, &t.g)]),
            };
            // (P_c - P_e) A_cv - F_M0 / (1 + x / delta)^2 - F_EM.
            let a_cv = self.combustion_valve.head_area_m2();
            let s = 1.0 + ev.xv_m / p.latch_decay_m;
            let latch_slope = 2.0 * p.latch_force_n / (p.latch_decay_m * s * s * s);
            f_cv = V {
                v: ev.combustion_valve_force_n,
                g: G::comb([
                    (a_cv, &pc.g),
                    (-a_cv, &pe.g),
                    (latch_slope, &G::unit(i, 1.0)),
                ]),
            };
        }
        let (mut mdot_3, mut hdot_3, mut xev_rate, mut f_ev) = (
            V::constant(0.0),
            V::constant(0.0),
            V::constant(0.0),
            V::constant(0.0),
        );
        if let Some(i) = l.exhaust_valve {
            let p = &prm.exhaust_valve;
            xev_rate = if free(self.parts.contact(Part::ExhaustValve)) {
                V {
                    v: ev.xev_rate_m_per_s,
                    g: G::unit(i + 1, 1.0),
                }
            } else {
                V::constant(0.0)
            };
            let area = V {
                v: p.cd * self.exhaust_valve.flow_area_m2(ev.xev_m),
                g: G::unit(
                    i,
                    p.cd * area_slope(p.head_radius_m, p.stem_radius_m, ev.xev_m),
                ),
            };
            mdot_3 = two_way(
                &self.law_e,
                &self.law_air,
                &area,
                (&pe, &te),
                (&c_atm, &c_tatm),
            );
            hdot_3 = if ev.mdot_3 >= 0.0 {
                let cp = self.gas_e.gas.cp_j_per_kg_k();
                V {
                    v: ev.hdot_3_w,
                    g: G::comb([(cp * te.v, &mdot_3.g), (cp * mdot_3.v, &te.g)]),
                }
            } else {
                V {
                    v: ev.hdot_3_w,
                    g: mdot_3.g.scaled(self.air.cp_j_per_kg_k() * tatm),
                }
            };
            let a_ev = self.exhaust_valve.head_area_m2();
            f_ev = V {
                v: ev.exhaust_valve_force_n,
                g: G::comb([
                    (-a_ev, &pe.g),
                    (-p.spring_n_per_m, &G::unit(i, 1.0)),
                    (-p.damping_n_s_per_m, &xev_rate.g),
                ]),
            };
        }
        let (mut mdot_4, mut mdot_5) = (V::constant(0.0), V::constant(0.0));
        if l.p.is_some() {
            let crack = prm.pump.cracking_pa;
            let pd4 = V {
                v: pp.v + crack,
                g: pp.g,
            };
            mdot_4 = flow(
                &self.law_air,
                &V::constant(prm.pump.inlet_cd_area_m2),
                &c_atm,
                &c_tatm,
                &pd4,
            );
            mdot_5 = flow(
                &self.law_p,
                &V::constant(prm.pump.outlet_cd_area_m2),
                &pp,
                &tp,
                &V::constant(ps + crack),
            );
        }
        let mut f_p = V::constant(0.0);
        if l.piston.is_some() {
            let p = &prm.piston;
            let a2 = p.area_m2 * p.area_m2;
            f_p = V {
                v: ev.piston_force,
                g: G::comb([
                    (a2, &pe.g),
                    (-a2, &pp.g),
                    (-p.stiffness_n_per_m, &ve.g),
                    (-self.piston.damping_n_s_per_m(), &ve_rate.g),
                ]),
            };
        }
        // Q_c = q' min(1, m_c / m_c(t_s)).
        let ms = self.chamber_mass_at_spark_kg;
        let qdot_c = if ms <= 0.0 {
            V::constant(0.0)
        } else {
            let ratio = y[l.c] / ms;
            let mut g = G::unit(l.q + 1, ratio.min(1.0));
            if ratio < 1.0 {
                g.0[l.c] = ev.q_rate_w / ms;
            }
            V { v: ev.qdot_c_w, g }
        };

        // Rows.
        jac[..n * n].fill(0.0);
        let mut put = |row: usize, g: &G| {
            jac[row * n..row * n + nd].copy_from_slice(&g.0[..nd]);
        };
        put(
            l.c,
            &G::comb([(1.0, &mdot_inj.g), (1.0, &mdot_1.g), (-1.0, &mdot_2.g)]),
        );
        put(
            l.c + 1,
            &G::comb([
                (h_supply, &mdot_inj.g),
                (h_air, &mdot_1.g),
                (-1.0, &hdot_2.g),
                (1.0, &qdot_c.g),
            ]),
        );
        put(l.q, &G::unit(l.q + 1, 1.0));
        if self.charge_energy_j > 0.0 {
            // q'' = w^2 (E_c - q) - 2 xi w q', w = K exp(-A / T_c).
            let w = self.heat.rate_per_s(ev.tc_k);
            let xi = self.heat.damping_ratio;
            let d_w = 2.0 * w * (self.charge_energy_j - ev.q_j) - 2.0 * xi * ev.q_rate_w;
            let dw_dt = w * self.heat.a_k / (ev.tc_k * ev.tc_k);
            let mut g = tc.g.scaled(d_w * dw_dt);
            g.0[l.q] += -w * w;
            g.0[l.q + 1] += -2.0 * xi * w;
            put(l.q + 1, &g);
        }
        let a = l.accumulators;
        put(a + acc::SUPPLY_MASS, &mdot_inj.g);
        put(a + acc::SUPPLY_ENTHALPY, &mdot_inj.g.scaled(h_supply));
        put(a + acc::HEAT_RELEASED, &qdot_c.g);
        let mut atm_mass = mdot_1.g;
        let mut atm_enthalpy = mdot_1.g.scaled(h_air);
        let mut pressure_work = G::ZERO;
        let mut actuator_work = G::ZERO;
        if let Some(i) = l.combustion_valve {
            if free(self.parts.contact(Part::CombustionValve)) {
                put(i, &G::unit(i + 1, 1.0));
                put(i + 1, &f_cv.g.scaled(1.0 / prm.combustion_valve.mass_kg));
            }
            let a_cv = self.combustion_valve.head_area_m2();
            let force = self.combustion_valve.pressure_force_n(ev.pc_pa, ev.pe_pa);
            pressure_work = G::comb([
                (a_cv * xv_rate.v, &pc.g),
                (-a_cv * xv_rate.v, &pe.g),
                (force, &xv_rate.g),
            ]);
            actuator_work = xv_rate.g.scaled(-prm.combustion_valve.em_force_n);
            if l.e.is_none() {
                atm_mass = G::comb([(1.0, &atm_mass), (-1.0, &mdot_2.g)]);
                atm_enthalpy = G::comb([(1.0, &atm_enthalpy), (-1.0, &hdot_2.g)]);
            }
        }
        if let (Some(e), Some(p), Some(pi), Some(x)) = (l.e, l.p, l.piston, l.exhaust_valve) {
            put(e, &G::comb([(1.0, &mdot_2.g), (-1.0, &mdot_3.g)]));
            put(
                e + 1,
                &G::comb([
                    (1.0, &hdot_2.g),
                    (-1.0, &hdot_3.g),
                    (-ve_rate.v, &pe.g),
                    (-pe.v, &ve_rate.g),
                ]),
            );
            let cp_p = self.gas_p.gas.cp_j_per_kg_k();
            let h5 = G::comb([(cp_p * tp.v, &mdot_5.g), (cp_p * mdot_5.v, &tp.g)]);
            put(p, &G::comb([(1.0, &mdot_4.g), (-1.0, &mdot_5.g)]));
            put(
                p + 1,
                &G::comb([
                    (h_air, &mdot_4.g),
                    (-1.0, &h5),
                    (ve_rate.v, &pp.g),
                    (pp.v, &ve_rate.g),
                ]),
            );
            if free(self.parts.contact(Part::Piston)) {
                put(pi, &G::unit(pi + 1, 1.0));
                put(pi + 1, &f_p.g.scaled(1.0 / prm.piston.mass_kg));
            }
            if free(self.parts.contact(Part::ExhaustValve)) {
                put(x, &G::unit(x + 1, 1.0));
                put(x + 1, &f_ev.g.scaled(1.0 / prm.exhaust_valve.mass_kg));
            }
            atm_mass = G::comb([(1.0, &atm_mass), (1.0, &mdot_4.g), (-1.0, &mdot_3.g)]);
            atm_enthalpy = G::comb([(1.0, &atm_enthalpy), (h_air, &mdot_4.g), (-1.0, &hdot_3.g)]);
            put(a + acc::RESERVOIR_MASS, &mdot_5.g);
            put(a + acc::RESERVOIR_ENTHALPY, &h5);
            let a2 = prm.piston.area_m2.powi(2);
            put(
                a + acc::PISTON_DAMPING,
                &ve_rate
                    .g
                    .scaled(2.0 * self.piston.damping_n_s_per_m() * ve_rate.v / a2),
            );
            put(
                a + acc::EXHAUST_VALVE_DAMPING,
                &xev_rate
                    .g
                    .scaled(2.0 * prm.exhaust_valve.damping_n_s_per_m * xev_rate.v),
            );
            let a_ev = self.exhaust_valve.head_area_m2();
            let force = self.exhaust_valve.pressure_force_n(ev.pe_pa, patm);
            pressure_work = G::comb([
                (1.0, &pressure_work),
                (-a_ev * xev_rate.v, &pe.g),
                (force, &xev_rate.g),
            ]);
            let sol = self
                .exhaust_valve
                .solenoid_force_n(self.inputs.exhaust_solenoid_on);
            actuator_work = G::comb([(1.0, &actuator_work), (sol, &xev_rate.g)]);
        }
        put(a + acc::ATMOSPHERE_MASS, &atm_mass);
        put(a + acc::ATMOSPHERE_ENTHALPY, &atm_enthalpy);
        put(a + acc::VALVE_PRESSURE_WORK, &pressure_work);
        put(a + acc::ACTUATOR_WORK, &actuator_work);
        Ok(true)
    }
}
