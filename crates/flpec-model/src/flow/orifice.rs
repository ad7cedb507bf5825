use crate::gas::Gas;
use crate::scalar::Scalar;

/// The orifice law (7)-(10) for one upstream gas, with its constants precomputed.
///
/// `mdot = Cd a P_u / sqrt(T_u) * phi(r)`, `r = P_d / P_u`, where
/// - choked, `r <= P_cr`: `phi = C_1`;
/// - subsonic: `phi = C_2 r^(1/gamma) sqrt(1 - r^((gamma-1)/gamma))`;
/// - **regularised** near `r = 1`: with `x = 1 - r` and the band width `x_0` (a fraction of the
///   upstream pressure, [`crate::params::FlowParams::regularisation_band`]), for `x < x_0`,
///   `phi = a x + b x^2`, with `a`, `b` such that `phi` and `d phi/dx` equal (7) at `x_0`. The
///   flow is then linear in the pressure difference at `dP -> 0` (slope `a Cd a / sqrt(T_u)`),
///   monotone, `C^1`, and exactly (7) outside the band. Inside the band it departs from (7) by
///   at most the difference between a square root and its tangent parabola (about 15 % of the
///   band-edge flow at mid-band; the band is narrow, so the mass moved there is small).
///
/// `C_1`, `C_2`, `P_cr` are (8)-(10) with the upstream `gamma` and `r`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowLaw {
    /// `C_1` \[sqrt(kg K / J)\], (8).
    pub c1: f64,
    /// `C_2` \[sqrt(kg K / J)\], (9).
    pub c2: f64,
    /// `P_cr` \[-\], the critical pressure ratio, (10).
    pub critical_ratio: f64,
    /// `x_0` \[-\], the regularisation band as a fraction of the upstream pressure.
    pub band: f64,
    inv_gamma: f64,
    k: f64,
    quad_a: f64,
    quad_b: f64,
}

impl FlowLaw {
    /// Precompute the law for upstream gas `gas` and band `band` (`0 < band < 1 - P_cr`).
    pub fn new(gas: Gas, band: f64) -> Self {
        let g = gas.gamma;
        let r = gas.r_j_per_kg_k;
        let c1 = (g / r * (2.0 / (g + 1.0)).powf((g + 1.0) / (g - 1.0))).sqrt();
        let c2 = (2.0 * g / (r * (g - 1.0))).sqrt();
        let critical_ratio = (2.0 / (g + 1.0)).powf(g / (g - 1.0));
        let mut law = FlowLaw {
            c1,
            c2,
            critical_ratio,
            band,
            inv_gamma: 1.0 / g,
            k: (g - 1.0) / g,
            quad_a: 0.0,
            quad_b: 0.0,
        };
        let x0 = band;
        let f = law.subsonic(1.0 - x0);
        let d = -law.subsonic_slope(1.0 - x0); // d phi / dx = - d phi / dr
        law.quad_b = (d * x0 - f) / (x0 * x0);
        law.quad_a = (2.0 * f - d * x0) / x0;
        law
    }

    /// (7) subsonic branch, unregularised.
    fn subsonic<S: Scalar>(&self, r: S) -> S {
        r.powf(self.inv_gamma) * self.c2 * (S::constant(1.0) - r.powf(self.k)).sqrt()
    }

    /// `d/dr` of the subsonic branch, for the band's coefficients in [`FlowLaw::new`] (the
    /// engine's derivatives come from [`Scalar`], not from here).
    fn subsonic_slope(&self, r: f64) -> f64 {
        let s = (1.0 - r.powf(self.k)).sqrt();
        self.c2
            * (self.inv_gamma * r.powf(self.inv_gamma - 1.0) * s
                - r.powf(self.inv_gamma) * self.k * r.powf(self.k - 1.0) / (2.0 * s))
    }

    /// The flux function `phi(r)` \[sqrt(kg K / J)\]: `0` for `r >= 1`, as described above.
    /// The branch is chosen on the value of `ratio`.
    pub fn flux<S: Scalar>(&self, ratio: S) -> S {
        if ratio.value() >= 1.0 {
            return S::constant(0.0);
        }
        let x = S::constant(1.0) - ratio;
        if x.value() < self.band {
            x * self.quad_a + x * self.quad_b * x
        } else if ratio.value() <= self.critical_ratio {
            S::constant(self.c1)
        } else {
            self.subsonic(ratio)
        }
    }

    /// The unregularised law (7) itself, for comparison.
    pub fn flux_exact(&self, ratio: f64) -> f64 {
        if ratio >= 1.0 {
            0.0
        } else if ratio <= self.critical_ratio {
            self.c1
        } else {
            self.subsonic(ratio)
        }
    }

    /// One-way mass flow \[kg/s\] `>= 0` through effective area `cd_area_m2` \[m^2\] from an
    /// upstream gas at `p_up_pa` \[Pa\], `t_up_k` \[K\] to a downstream pressure `p_down_pa` \[Pa\];
    /// zero when `p_down_pa >= p_up_pa`.
    pub fn mass_flow_kg_per_s<S: Scalar>(
        &self,
        cd_area_m2: S,
        p_up_pa: S,
        t_up_k: S,
        p_down_pa: S,
    ) -> S {
        if p_up_pa.value() <= p_down_pa.value() || cd_area_m2.value() <= 0.0 {
            return S::constant(0.0);
        }
        cd_area_m2 * p_up_pa / t_up_k.sqrt() * self.flux(p_down_pa / p_up_pa)
    }

    /// Two-way mass flow \[kg/s\], positive from port a to port b. Each direction uses its own
    /// upstream gas law: `self` when a is upstream, `law_b` when b is.
    pub fn two_way_kg_per_s<S: Scalar>(
        &self,
        law_b: &FlowLaw,
        cd_area_m2: S,
        (p_a_pa, t_a_k): (S, S),
        (p_b_pa, t_b_k): (S, S),
    ) -> S {
        if p_a_pa.value() >= p_b_pa.value() {
            self.mass_flow_kg_per_s(cd_area_m2, p_a_pa, t_a_k, p_b_pa)
        } else {
            -law_b.mass_flow_kg_per_s(cd_area_m2, p_b_pa, t_b_k, p_a_pa)
        }
    }
}

/// A one-way orifice that opens when the upstream pressure exceeds the downstream one by its
/// cracking pressure; it then flows as an orifice into `P_d + P_crack`. Never flows backwards.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckValve {
    /// `Cd a` \[m^2\].
    pub cd_area_m2: f64,
    /// Cracking pressure \[Pa\], `>= 0`.
    pub cracking_pa: f64,
}

impl CheckValve {
    /// Mass flow \[kg/s\] `>= 0` from upstream to downstream.
    pub fn mass_flow_kg_per_s<S: Scalar>(
        &self,
        law: &FlowLaw,
        p_up_pa: S,
        t_up_k: S,
        p_down_pa: S,
    ) -> S {
        law.mass_flow_kg_per_s(
            S::constant(self.cd_area_m2),
            p_up_pa,
            t_up_k,
            p_down_pa + self.cracking_pa,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const MIX: Gas = Gas {
        gamma: 1.3,
        r_j_per_kg_k: 287.0,
    };
    const AIR: Gas = Gas {
        gamma: 1.4,
        r_j_per_kg_k: 287.0,
    };

    fn law() -> FlowLaw {
        FlowLaw::new(MIX, 0.005)
    }

    #[test]
    fn constants_match_closed_forms() {
        let l = FlowLaw::new(AIR, 0.005);
        assert!((l.critical_ratio - 0.528_281_787_717_174_5).abs() < 1e-12);
        // C_2 at the critical ratio equals C_1: the choked/subsonic switch is continuous.
        assert!((l.subsonic(l.critical_ratio) / l.c1 - 1.0).abs() < 1e-12);
        assert!(l.subsonic_slope(l.critical_ratio).abs() < 1e-9 * l.c1);
    }

    #[test]
    fn regularised_matches_exact_law_at_band_edge_in_value_and_slope() {
        let l = law();
        let x0 = l.band;
        let r = 1.0 - x0;
        let inside = l.quad_a * x0 + l.quad_b * x0 * x0;
        assert!((inside / l.subsonic(r) - 1.0).abs() < 1e-12);
        let inside_slope = l.quad_a + 2.0 * l.quad_b * x0;
        assert!((inside_slope / -l.subsonic_slope(r) - 1.0).abs() < 1e-10);
        assert!(
            l.quad_a > 0.0 && l.quad_a.is_finite(),
            "finite positive slope at dP = 0"
        );
    }

    proptest! {
        #[test]
        fn exact_outside_the_band(r in 0.0f64..0.995) {
            let l = law();
            prop_assert!((l.flux(r) - l.flux_exact(r)).abs() <= 1e-12 * l.flux_exact(r));
        }

        #[test]
        fn continuous_and_monotone_in_pressure_difference(p_u in 1e4f64..5e6, r in 0.0f64..1.0, dr in 1e-9f64..1e-3) {
            let l = law();
            let a = l.mass_flow_kg_per_s(1e-6, p_u, 300.0, p_u * r);
            let b = l.mass_flow_kg_per_s(1e-6, p_u, 300.0, p_u * (r - dr).max(0.0));
            prop_assert!(b >= a - 1e-15 * a.abs(), "more pressure difference, less flow");
        }

        #[test]
        fn zero_at_equal_pressure_and_antisymmetric(p in 1e4f64..5e6, t_a in 200f64..3000.0, t_b in 200f64..3000.0, dp in -2e5f64..2e5) {
            let l = law();
            prop_assert_eq!(l.two_way_kg_per_s(&l, 1e-6, (p, t_a), (p, t_b)), 0.0);
            let pb = (p + dp).max(1.0);
            let ab = l.two_way_kg_per_s(&l, 1e-6, (p, t_a), (pb, t_b));
            let ba = l.two_way_kg_per_s(&l, 1e-6, (pb, t_b), (p, t_a));
            prop_assert_eq!(ab, -ba);
        }

        #[test]
        fn check_valve_never_flows_backwards(p_u in 0.0f64..5e6, p_d in 0.0f64..5e6, crack in 0.0f64..1e5) {
            let v = CheckValve { cd_area_m2: 1e-5, cracking_pa: crack };
            let m = v.mass_flow_kg_per_s(&law(), p_u, 300.0, p_d);
            prop_assert!(m >= 0.0);
            if p_u <= p_d + crack { prop_assert_eq!(m, 0.0); }
        }
    }

    #[test]
    fn dual_numbers_differentiate_the_law_on_every_branch() {
        use crate::scalar::Dual;
        let l = law();
        let (a, t) = (2e-6, 450.0);
        let p_u = 6e5;
        // Choked, subsonic, in the band; away from the switches.
        for r in [0.2, 0.7, 0.9, 0.998] {
            let p_d = r * p_u;
            let args = [a, p_u, t, p_d];
            let x: [Dual<4>; 4] = std::array::from_fn(|k| Dual::variable(args[k], k));
            let d = l.mass_flow_kg_per_s(x[0], x[1], x[2], x[3]);
            assert_eq!(
                d.value,
                l.mass_flow_kg_per_s(a, p_u, t, p_d),
                "the f64 law's bits"
            );
            for k in 0..4 {
                let h = 1e-6 * args[k];
                let at = |s: f64| {
                    let mut x = args;
                    x[k] += s * h;
                    l.mass_flow_kg_per_s(x[0], x[1], x[2], x[3])
                };
                let fd = (at(1.0) - at(-1.0)) / (2.0 * h);
                let scale = d.value / args[k];
                assert!(
                    (d.gradient[k] - fd).abs() <= 1e-6 * scale,
                    "r {r}, argument {k}: {} vs {fd}",
                    d.gradient[k]
                );
            }
        }
        // Zero flow (no pressure difference, or no area): zero derivatives.
        let zero = |pd: f64, area: f64| {
            let x = [area, p_u, t, pd];
            let x: [Dual<4>; 4] = std::array::from_fn(|k| Dual::variable(x[k], k));
            l.mass_flow_kg_per_s(x[0], x[1], x[2], x[3]).gradient
        };
        assert_eq!(zero(p_u, a), [0.0; 4]);
        assert_eq!(zero(0.5 * p_u, 0.0), [0.0; 4]);
        // Choked: independent of the downstream pressure.
        assert_eq!(l.flux(Dual::<1>::variable(0.3, 0)).gradient, [0.0]);
    }

    #[test]
    fn finite_slope_at_zero_difference() {
        let l = law();
        let p = 5e5;
        let dp = 1e-3;
        let slope = l.mass_flow_kg_per_s(1e-6, p + dp, 300.0, p) / dp;
        let slope2 = l.mass_flow_kg_per_s(1e-6, p + 2.0 * dp, 300.0, p) / (2.0 * dp);
        assert!(slope.is_finite() && slope > 0.0);
        assert!((slope2 / slope - 1.0).abs() < 1e-6, "linear near zero");
    }
}
