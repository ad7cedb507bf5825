use crate::scalar::Scalar;
use std::f64::consts::PI;

/// The geometry of a poppet valve: a disc of radius `r` on a stem of radius `r_stem`, lifted
/// off a seat of the same radius. Both valves' flow areas, (20) and (22), are this one law.
///
/// The gas sees the curtain `2 pi r x` around the lifted disc until it exceeds the port's
/// annulus `pi (r^2 - r_stem^2)`: `a(x) = min(2 pi r max(x, 0), pi (r^2 - r_stem^2))` \[m^2\],
/// continuous, with a kink where it saturates ([`Poppet::saturation_lift_m`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Poppet {
    /// Disc (head) radius `r` \[m\].
    pub head_radius_m: f64,
    /// Stem radius `r_stem` \[m\], `< r`.
    pub stem_radius_m: f64,
}

impl Poppet {
    /// The disc's area `pi r^2` \[m^2\], the area the pressures act on.
    pub fn head_area_m2(&self) -> f64 {
        PI * self.head_radius_m.powi(2)
    }

    /// The port's annulus `pi (r^2 - r_stem^2)` \[m^2\], the largest flow area.
    pub fn annulus_area_m2(&self) -> f64 {
        PI * (self.head_radius_m.powi(2) - self.stem_radius_m.powi(2))
    }

    /// Geometric flow area \[m^2\] at lift `lift_m` \[m\]:
    /// `min(2 pi r max(x, 0), pi (r^2 - r_stem^2))`.
    pub fn flow_area_m2<S: Scalar>(&self, lift_m: S) -> S {
        (lift_m.max(S::constant(0.0)) * (2.0 * PI * self.head_radius_m))
            .min(S::constant(self.annulus_area_m2()))
    }

    /// The lift above which the area saturates, `(r^2 - r_stem^2) / (2 r)` \[m\].
    pub fn saturation_lift_m(&self) -> f64 {
        (self.head_radius_m.powi(2) - self.stem_radius_m.powi(2)) / (2.0 * self.head_radius_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar::Dual;

    #[test]
    fn curtain_then_annulus() {
        let p = Poppet {
            head_radius_m: 6.35e-3,
            stem_radius_m: 2.0e-3,
        };
        let (r, xs) = (p.head_radius_m, p.saturation_lift_m());
        assert!((xs - (r * r - 4e-6) / (2.0 * r)).abs() < 1e-15);
        assert!((p.flow_area_m2(0.5 * xs) - PI * r * xs).abs() < 1e-15);
        assert!((p.flow_area_m2(xs) - p.annulus_area_m2()).abs() < 1e-9 * p.annulus_area_m2());
        assert_eq!(p.flow_area_m2(2.9e-3), p.annulus_area_m2());
        assert_eq!(p.flow_area_m2(0.0), 0.0);
        assert_eq!(
            p.flow_area_m2(-1e-6),
            0.0,
            "no negative area below the seat"
        );
        // Slopes: the curtain's 2 pi r while lifted below saturation, zero shut or saturated.
        let slope = |x: f64| p.flow_area_m2(Dual::<1>::variable(x, 0)).gradient[0];
        assert_eq!(slope(0.5 * xs), 2.0 * PI * r);
        assert_eq!(slope(0.0), 0.0);
        assert_eq!(slope(2.0 * xs), 0.0);
    }
}
