use super::{Poppet, Travel};
use crate::params::ExhaustValveParams;
use crate::scalar::Scalar;

/// The solenoid exhaust valve between chamber e and the atmosphere, (21)-(22) as corrected
/// in MODEL.md 5.
///
/// Lift `x_ev` \[m\] in `[0, x_ev,max]`, positive opening **into** e. Equation of motion:
/// `m_ev x_ev'' = (P_atm - P_e) A_ev - k_ev (x_ev + x_ev0) - b_ev x_ev' + F_sol`, with
/// `A_ev = pi r_ex^2` (the paper's `A_ev^2` is a typo) and `F_sol = F_sol,on` while commanded.
#[derive(Clone, Debug, PartialEq)]
pub struct ExhaustValve {
    /// Its parameters.
    pub params: ExhaustValveParams,
}

impl ExhaustValve {
    /// Its disc and stem.
    pub fn poppet(&self) -> Poppet {
        Poppet {
            head_radius_m: self.params.head_radius_m,
            stem_radius_m: self.params.stem_radius_m,
        }
    }

    /// `A_ev = pi r_ex^2` \[m^2\].
    pub fn head_area_m2(&self) -> f64 {
        self.poppet().head_area_m2()
    }

    /// The travel `[0, x_ev,max]` \[m\].
    pub fn travel(&self) -> Travel {
        Travel {
            lower: 0.0,
            upper: self.params.max_lift_m,
        }
    }

    /// Solenoid force \[N\]: `F_sol,on` when `on`, else 0.
    pub fn solenoid_force_n(&self, on: bool) -> f64 {
        if on {
            self.params.solenoid_force_n
        } else {
            0.0
        }
    }

    /// Pressure force \[N\], `(P_atm - P_e) A_ev`, opening when positive.
    pub fn pressure_force_n<S: Scalar>(&self, pe_pa: S, patm_pa: f64) -> S {
        (S::constant(patm_pa) - pe_pa) * self.head_area_m2()
    }

    /// Net opening force (21) \[N\] at lift `x` \[m\], velocity `v` \[m/s\].
    pub fn net_force_n<S: Scalar>(
        &self,
        lift_m: S,
        velocity_m_per_s: S,
        pe_pa: S,
        patm_pa: f64,
        solenoid_on: bool,
    ) -> S {
        let p = &self.params;
        self.pressure_force_n(pe_pa, patm_pa)
            - (lift_m + p.preload_m) * p.spring_n_per_m
            - velocity_m_per_s * p.damping_n_s_per_m
            + self.solenoid_force_n(solenoid_on)
    }

    /// Spring energy \[J\], `k_ev (x + x_ev0)^2 / 2`.
    pub fn spring_energy_j(&self, lift_m: f64) -> f64 {
        0.5 * self.params.spring_n_per_m * (lift_m + self.params.preload_m).powi(2)
    }

    /// Power dissipated by viscous friction \[W\], `b_ev x'^2`.
    pub fn damping_power_w<S: Scalar>(&self, velocity_m_per_s: S) -> S {
        velocity_m_per_s * self.params.damping_n_s_per_m * velocity_m_per_s
    }

    /// Geometric flow area (22) \[m^2\]: `min(2 pi r_ex x_ev, pi (r_ex^2 - r_ex,stem^2))`
    /// ([`Poppet::flow_area_m2`]).
    pub fn flow_area_m2<S: Scalar>(&self, lift_m: S) -> S {
        self.poppet().flow_area_m2(lift_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solenoid_opens_against_spring_and_pressure() {
        let v = ExhaustValve {
            params: ExhaustValveParams::default(),
        };
        let patm = 101_325.0;
        // Spring preload 10 N: without the solenoid the valve stays shut at any P_e >= 0.
        assert!(v.net_force_n(0.0, 0.0, 0.0, patm, false) < 0.0);
        // With 40 N it opens while P_e < P_atm + 30 N / A_ev.
        let pe_limit = patm + 30.0 / v.head_area_m2();
        assert!(v.net_force_n(0.0, 0.0, pe_limit * 0.999, patm, true) > 0.0);
        assert!(v.net_force_n(0.0, 0.0, pe_limit * 1.001, patm, true) < 0.0);
    }
}
