use super::{Poppet, Travel};
use crate::params::CombustionValveParams;
use crate::scalar::Scalar;

/// The magnetically latched combustion valve between chambers c and e, (19)-(20).
///
/// Lift `x_v` \[m\] in `[0, x_v,max]`, positive opening. Equation of motion (MODEL.md 4):
/// `m_cv x_v'' = (P_c - P_e) A_cv - F_M(x_v) - F_EM`, with the latch
/// `F_M(x) = F_M0 / (1 + x / delta_M)^2` acting to close (the paper's sign in (19) read as a
/// magnitude). On its seat it lifts off exactly when `(P_c - P_e) A_cv > F_M0 + F_EM`.
#[derive(Clone, Debug, PartialEq)]
pub struct CombustionValve {
    /// Its parameters.
    pub params: CombustionValveParams,
}

impl CombustionValve {
    /// Its disc and stem.
    pub fn poppet(&self) -> Poppet {
        Poppet {
            head_radius_m: self.params.head_radius_m,
            stem_radius_m: self.params.stem_radius_m,
        }
    }

    /// `A_cv = pi r_v^2` \[m^2\], the head area the pressures act on.
    pub fn head_area_m2(&self) -> f64 {
        self.poppet().head_area_m2()
    }

    /// The travel `[0, x_v,max]` \[m\].
    pub fn travel(&self) -> Travel {
        Travel {
            lower: 0.0,
            upper: self.params.max_lift_m,
        }
    }

    /// Latch force `F_M(x)` \[N\], closing, falling with the gap.
    pub fn latch_force_n<S: Scalar>(&self, lift_m: S) -> S {
        let p = &self.params;
        S::constant(p.latch_force_n) / (lift_m / p.latch_decay_m + 1.0).powi(2)
    }

    /// Potential energy \[J\] of the latch, `int_0^x F_M = F_M0 delta_M (1 - 1/(1 + x/delta_M))`.
    pub fn latch_energy_j(&self, lift_m: f64) -> f64 {
        let p = &self.params;
        p.latch_force_n * p.latch_decay_m * (1.0 - 1.0 / (1.0 + lift_m / p.latch_decay_m))
    }

    /// Net opening force \[N\], (19): `(P_c - P_e) A_cv - F_M(x) - F_EM`.
    pub fn net_force_n<S: Scalar>(&self, lift_m: S, pc_pa: S, pe_pa: S) -> S {
        (pc_pa - pe_pa) * self.head_area_m2() - self.latch_force_n(lift_m) - self.params.em_force_n
    }

    /// Force of the gas pressures alone \[N\], `(P_c - P_e) A_cv` (its work is booked in the
    /// energy balance: the model neglects the valve's swept volume).
    pub fn pressure_force_n<S: Scalar>(&self, pc_pa: S, pe_pa: S) -> S {
        (pc_pa - pe_pa) * self.head_area_m2()
    }

    /// Geometric flow area (20) \[m^2\]: `min(2 pi r_v x_v, pi (r_v^2 - r_stem^2))`
    /// ([`Poppet::flow_area_m2`]).
    pub fn flow_area_m2<S: Scalar>(&self, lift_m: S) -> S {
        self.poppet().flow_area_m2(lift_m)
    }

    /// The lift above which the area saturates, `(r_v^2 - r_stem^2) / (2 r_v)` \[m\].
    pub fn saturation_lift_m(&self) -> f64 {
        self.poppet().saturation_lift_m()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::{Contact, Crossed};
    use std::f64::consts::PI;

    #[test]
    fn lifts_off_exactly_at_latch_plus_em_force() {
        let params = CombustionValveParams {
            em_force_n: 15.0,
            ..Default::default()
        };
        let v = CombustionValve { params };
        let pe = 101_325.0;
        let threshold = pe + (120.0 + 15.0) / v.head_area_m2();
        let t = v.travel();
        let below = v.net_force_n(0.0, threshold * (1.0 - 1e-9), pe);
        let above = v.net_force_n(0.0, threshold * (1.0 + 1e-9), pe);
        assert_eq!(
            t.settle(Contact::Lower, 0.0, 0.0, below, Crossed::default())
                .contact,
            Contact::Lower
        );
        assert_eq!(
            t.settle(Contact::Lower, 0.0, 0.0, above, Crossed::default())
                .contact,
            Contact::Free
        );
    }

    #[test]
    fn flow_area_saturates_at_annulus() {
        let v = CombustionValve {
            params: CombustionValveParams::default(),
        };
        let xs = v.saturation_lift_m();
        let r = 6.35e-3;
        assert!((xs - (r * r - 4e-6) / (2.0 * r)).abs() < 1e-15);
        assert!((v.flow_area_m2(0.5 * xs) - PI * r * xs).abs() < 1e-15);
        let full = PI * (r * r - 4e-6);
        assert!((v.flow_area_m2(xs) - full).abs() < 1e-15 * 1e6);
        assert_eq!(v.flow_area_m2(2.9e-3), full);
        assert_eq!(v.flow_area_m2(0.0), 0.0);
    }

    #[test]
    fn latch_energy_is_the_integral_of_its_force() {
        let v = CombustionValve {
            params: CombustionValveParams::default(),
        };
        let (x, n) = (2e-3, 100_000);
        let h = x / n as f64;
        let mut w = 0.0;
        for i in 0..n {
            w += v.latch_force_n((i as f64 + 0.5) * h) * h;
        }
        assert!((w / v.latch_energy_j(x) - 1.0).abs() < 1e-8);
    }
}
