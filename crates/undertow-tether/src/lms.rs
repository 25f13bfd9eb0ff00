//! The lumped-mass-spring baseline: every link a spring-damper that cannot push.

/// Tension \[N\] of a link of length `l` \[m\], rate `ldot` [m/s] and given length `lg` \[m\]:
/// max(0, k e + c de/dt) with the strain e = (l - lg) / l_ref, written with the gains per metre
/// `ks = k / l_ref` [N/m] and `cs = c / l_ref` [N s/m]. l_ref is the full link length: equal to
/// `lg` except for a link partly coiled on a winch, whose stiffness must not grow as it shortens.
#[inline(always)]
pub fn tension(ks: f64, cs: f64, l: f64, ldot: f64, lg: f64) -> f64 {
    (ks * (l - lg) + cs * ldot).max(0.0)
}

/// `tension` without damping, which then needs no rate: the same value (but for the sign of a
/// zero) without computing one.
#[inline(always)]
pub fn spring_tension(ks: f64, l: f64, lg: f64) -> f64 {
    (ks * (l - lg)).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spring_link_cannot_push() {
        assert_eq!(tension(1e4, 0.0, 0.9, 0.0, 1.0), 0.0);
        assert!((tension(1e4, 0.0, 1.01, 0.0, 1.0) - 100.0).abs() < 1e-9);
        assert!((tension(1e4, 10.0, 1.0, 0.5, 1.0) - 5.0).abs() < 1e-12);
        for (l, ldot) in [(0.9, 0.3), (1.01, -2.0), (1.2, 0.0)] {
            assert_eq!(spring_tension(1e4, l, 1.0), tension(1e4, 0.0, l, ldot, 1.0));
        }
    }
}
