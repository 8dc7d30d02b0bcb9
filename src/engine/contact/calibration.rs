//! Damping ratio β for a requested restitution under the Hertz law with a δ^{1/4} dashpot.
//!
//! With Fn = K δ^{3/2} (K = (4/3)E*√R*) and a dashpot C = 2β√(m* s E* √(R*δ)) (s = 2 for
//! the tangent stiffness, 4/3 for the secant one), scaling δ by δ0 = (m* v²/K)^{2/5} and
//! time by δ0/v turns a head-on impact at any speed v into one dimensionless problem
//! (Tsuji, Tanaka & Ishida 1992, Powder Technol. 71; Thornton et al. 2013, Powder
//! Technol. 233, for the no-tension rule):
//!
//!   x'' = −max(0, x^{3/2} + 2β√(3s/4) x^{1/4} x'),   x(0) = 0, x'(0) = 1,
//!
//! where the `max` is the paper's no-tension rule (the total normal force is never
//! attractive). The contact ends when the force first reaches zero while unloading (after
//! that x'' = 0 and the bodies separate at constant speed), so the restitution is −x' at
//! that instant. It depends on β and s only; we solve it with fixed-step RK4 and invert it
//! by bisection, once per material pair.

use crate::error::{Error, Result};

/// β = −ln ε / √(π² + ln² ε): exact restitution for a *linear* spring–dashpot, and the
/// magnitude of the paper's Eq. 3c factor.
pub fn linear_beta(restitution: f64) -> f64 {
    let l = restitution.ln();
    -l / (std::f64::consts::PI.powi(2) + l * l).sqrt()
}

/// Dimensionless step: the restitution is converged to ~2e-7 (checked in
/// the tests by halving it).
const H: f64 = 2.0e-4;

/// Restitution of a head-on Hertz impact with damping ratio `beta` and dashpot stiffness
/// factor `s`, with the no-tension rule (`no_tension = true`) or with tension allowed
/// (the contact then ends when the overlap returns to zero).
pub fn restitution_for_beta(beta: f64, s: f64, no_tension: bool) -> f64 {
    restitution_with_step(beta, s, no_tension, H)
}

fn restitution_with_step(beta: f64, s: f64, no_tension: bool, h: f64) -> f64 {
    let c = 2.0 * beta * (0.75 * s).sqrt();
    // Raw force (positive repulsive) for state (x, u = x').
    let force = |x: f64, u: f64| {
        let xp = x.max(0.0);
        let q = xp.sqrt();
        xp * q + c * q.sqrt() * u
    };
    let accel = |x: f64, u: f64| {
        let f = force(x, u);
        if no_tension {
            -f.max(0.0)
        } else {
            -f
        }
    };
    let (mut x, mut u) = (0.0f64, 1.0f64);
    let mut t = 0.0;
    loop {
        // RK4 on (x, u).
        let (k1x, k1u) = (u, accel(x, u));
        let (k2x, k2u) = (
            u + 0.5 * h * k1u,
            accel(x + 0.5 * h * k1x, u + 0.5 * h * k1u),
        );
        let (k3x, k3u) = (
            u + 0.5 * h * k2u,
            accel(x + 0.5 * h * k2x, u + 0.5 * h * k2u),
        );
        let (k4x, k4u) = (u + h * k3u, accel(x + h * k3x, u + h * k3u));
        let xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let un = u + h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        t += h;
        if un < 0.0 {
            // Unloading: the end is where the force (no tension) or the overlap vanishes.
            let (g0, g1) = if no_tension {
                (force(x, u), force(xn, un))
            } else {
                (x, xn)
            };
            if g1 <= 0.0 {
                // Linear interpolation of the velocity at the crossing.
                let w = if g0 > g1 { g0 / (g0 - g1) } else { 1.0 };
                return -(u + w * (un - u));
            }
        }
        x = xn;
        u = un;
        if t > 1.0e3 {
            // Critically over-damped: the bodies stay together.
            return 0.0;
        }
    }
}

/// β such that [`restitution_for_beta`] with the tangent stiffness (s = 2) and the
/// no-tension rule gives exactly `restitution` (to 1e-12 in ε).
pub fn beta_for_restitution(restitution: f64) -> Result<f64> {
    if !(restitution > 0.0 && restitution <= 1.0) {
        return Err(Error::invalid("restitution", restitution, "(0, 1]"));
    }
    if restitution == 1.0 {
        return Ok(0.0);
    }
    let s = 2.0;
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while restitution_for_beta(hi, s, true) > restitution {
        hi *= 2.0;
        if hi > 1.0e4 {
            return Err(Error::invalid(
                "restitution",
                restitution,
                "a value the no-tension Hertz dashpot can reach (too close to 0)",
            ));
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if restitution_for_beta(mid, s, true) > restitution {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-13 * hi.max(1e-3) {
            break;
        }
    }
    Ok(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elastic_rebounds_fully() {
        let e = restitution_for_beta(0.0, 2.0, true);
        assert!((e - 1.0).abs() < 1e-9, "{e}");
    }

    #[test]
    fn step_is_converged() {
        for beta in [0.05, 0.2, 0.5] {
            let a = restitution_with_step(beta, 2.0, true, H);
            let b = restitution_with_step(beta, 2.0, true, H / 2.0);
            assert!((a - b).abs() < 5e-7, "beta {beta}: {a} vs {b}");
        }
    }

    #[test]
    fn inverse_round_trips() {
        for eps in [0.3, 0.5, 0.75, 0.9, 0.99] {
            let beta = beta_for_restitution(eps).unwrap();
            let back = restitution_for_beta(beta, 2.0, true);
            assert!((back - eps).abs() < 1e-10, "{eps} -> {beta} -> {back}");
        }
    }

    /// Independently computed restitutions, quoted to three figures, for the linear β at
    /// ε = 0.75: 0.730 (tangent, tension), 0.744 (tangent, no tension), 0.773 (secant,
    /// tension), 0.784 (secant, no tension); and 0.763 for LIGGGHTS's factor √(5/6)
    /// (Antypov & Elliott 2011) with no tension.
    #[test]
    fn matches_reference_values_for_linear_beta() {
        let b = linear_beta(0.75);
        let cases = [
            (2.0, false, 0.730),
            (2.0, true, 0.744),
            (4.0 / 3.0, false, 0.773),
            (4.0 / 3.0, true, 0.784),
        ];
        for (s, nt, want) in cases {
            let got = restitution_for_beta(b, s, nt);
            assert!(
                (got - want).abs() < 1.5e-3,
                "s {s} nt {nt}: {got} vs {want}"
            );
        }
        // √(5/6)β with tension reproduces ε exactly (Antypov & Elliott 2011).
        let got = restitution_for_beta((5.0f64 / 6.0).sqrt() * b, 2.0, false);
        assert!((got - 0.75).abs() < 2e-3, "{got}");
        let got = restitution_for_beta((5.0f64 / 6.0).sqrt() * b, 2.0, true);
        assert!((got - 0.763).abs() < 1.5e-3, "{got}");
    }
}
