//! The seed paper's contact law, Eq. 1–3 (PFC3D v4 Hertz–Mindlin with viscous damping),
//! as one pure function of the contact's geometry, kinematics and stored shear force.
//!
//! Order of operations, as PFC's manual (quoted in the paper's §2) prescribes:
//! 1. elastic normal force from the secant stiffness (Eq. 1a, 2a);
//! 2. the stored shear force is turned into the current contact plane, then incremented by
//!    −ks ΔUs with ks the Mindlin tangent stiffness (Eq. 1b, 2b), ΔUs = vt dt;
//! 3. Coulomb check |Fs| ≤ μ|Fn| (Eq. 1c): a sliding contact is scaled back to the limit;
//! 4. viscous damping Dn = −Cn vn, Ds = −Cs vt (Eq. 3, C = 2β√(m k)), computed after the
//!    slip check: no viscous shear force while sliding; the total normal force
//!    Fn + Dn is never attractive (Dn ≥ −Fn).

use crate::engine::contact::material::PairCoeffs;
use crate::engine::real::{add, dot, norm, scale, select3, sub, Real, V3};

/// History of one contact (or of a lane of contacts). `ks == 0` means "no contact last
/// step".
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShearState<R: Real = f64> {
    pub shear: [R; 3],
    pub ks: R,
    /// The dashpot force on i the last step applied (normal + shear, Eq. 3), kept only
    /// when the energy ledger is on: the ledger books the dashpots' work over a step as
    /// the trapezoid of the last and the current force (see [`ContactOutput`]); zero
    /// otherwise and for a new contact. The law's force never reads it.
    pub damping: [R; 3],
}

impl ShearState {
    /// The same contact seen from the other body: the forces on it (the stored shear and
    /// dashpot forces) reversed.
    pub fn flipped(self) -> Self {
        Self {
            shear: scale(self.shear, -1.0),
            damping: scale(self.damping, -1.0),
            ..self
        }
    }
}

/// What the law needs of one touching pair (or of a lane of pairs). `n` points from body j
/// to body i; `vrel` is the velocity of i's contact point relative to j's.
#[derive(Clone, Copy, Debug)]
pub struct ContactInput<R: Real = f64> {
    pub n: V3<R>,
    pub overlap: R,
    pub r_eff: R,
    pub m_eff: R,
    pub vrel: V3<R>,
    pub dt: R,
}

/// The law's result. `force` acts on i (and −`force` on j), at the contact point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactOutput<R: Real = f64> {
    pub force: V3<R>,
    /// History to store for the next step: the elastic shear force (in the contact
    /// plane) and the shear stiffness it was stored with.
    pub history: ShearState<R>,
    /// Elastic normal force magnitude (Eq. 1a), ≥ 0.
    pub fn_elastic: R,
    /// Total normal force magnitude (elastic + viscous), ≥ 0.
    pub fn_total: R,
    pub sliding: R::Mask,
    /// Power dissipated by the normal and shear dashpots (W), as velocity Verlet applies
    /// them: the step's relative displacement `vrel dt` (the drift's, at the half-step
    /// velocities the law reads) times the mean of the dashpot force the last step applied
    /// (`old.damping`) and this step's, −½(D_old + D)·vrel, so that with ΔE of the
    /// kinetic energy the ledger's residual is the integrator's own second-order error
    /// (the force-times-the-end-velocity −D·vrel is first order: closure ∝ 1/N). The
    /// normal part is the one along the current normal; signed (a step's mean can be
    /// negative where the dashpot force changes sign).
    pub damping_power_n: R,
    pub damping_power_t: R,
    /// Energy dissipated by Coulomb slip this step (J, ≥ 0).
    pub slip_energy: R,
    /// Elastic energy stored in the normal and shear springs (J).
    pub elastic_energy: R,
    /// Energy the shear spring gains when ks changes under a stored force (J, signed):
    /// |Fs|²/2 (1/ks_new − 1/ks_old). The incremental law (Eq. 1b) keeps Fs when the
    /// overlap, and with it ks, changes, so it is not conservative; this books it.
    pub stiffness_energy: R,
}

/// Which optional parts of the law a scene uses, fixed for a whole run so the pair loop
/// is specialised once, outside the loop, and an unused part costs nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct LawParts {
    /// Coulomb friction and the tangential spring (paper Eq. 1b, 3).
    pub friction: bool,
    /// Viscous damping (paper Eq. 2).
    pub damping: bool,
}

/// The optional parts of the law as compile-time constants: [`law`] is generic over a
/// type with this trait, so a part that is off is not in the compiled law. The pair
/// kernel's [`PairParts`](crate::engine::kernel::parts::PairParts) extends it.
pub trait LawSet {
    /// Coulomb friction and the tangential spring (paper Eq. 1b, 1c, 3b).
    const FRICTION: bool;
    /// Viscous damping (paper Eq. 3).
    const DAMPING: bool;
}

/// The [`LawSet`] with friction `FRICTION` and damping `DAMPING`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Law<const FRICTION: bool, const DAMPING: bool>;

impl<const F: bool, const D: bool> LawSet for Law<F, D> {
    const FRICTION: bool = F;
    const DAMPING: bool = D;
}

/// The coefficients the law reads (a subset of [`PairCoeffs`]), per lane.
#[derive(Clone, Copy, Debug)]
pub struct LawCoeffs<R: Real = f64> {
    pub k_hertz: R,
    pub kt_coef: R,
    pub mu: R,
    pub gamma_n: R,
    pub gamma_t: R,
}

impl<R: Real> LawCoeffs<R> {
    /// The same coefficients in every lane.
    #[inline(always)]
    pub fn splat(c: &PairCoeffs) -> Self {
        Self {
            k_hertz: R::splat(c.k_hertz),
            kt_coef: R::splat(c.kt_coef),
            mu: R::splat(c.mu),
            gamma_n: R::splat(c.gamma_n),
            gamma_t: R::splat(c.gamma_t),
        }
    }
}

/// Evaluate the contact law (paper Eq. 1–3) for one pair: the scalar reference, the same
/// formula as the SIMD kernel's ([`law`] at `f64`). `FRICTION` and `DAMPING` remove the
/// shear spring and the dashpots at compile time when a scene does not use them.
#[inline(always)]
pub fn hertz_mindlin<const FRICTION: bool, const DAMPING: bool>(
    c: &PairCoeffs,
    inp: &ContactInput,
    old: ShearState,
) -> ContactOutput {
    law::<f64, Law<FRICTION, DAMPING>>(&LawCoeffs::splat(c), inp, old)
}

/// The contact law (paper Eq. 1–3), written once for a pair (`R = f64`) or a lane of
/// pairs (`R = SimdReal`). Every branch of the law is a select on a mask computed the same
/// way on both types, and every operation is IEEE-exact in a fixed order, so a lane gives
/// the scalar result bit for bit (`tests/simd_parity.rs`). `S` says which optional parts
/// are compiled in.
#[inline(always)]
pub fn law<R: Real, S: LawSet>(
    c: &LawCoeffs<R>,
    inp: &ContactInput<R>,
    old: ShearState<R>,
) -> ContactOutput<R> {
    let (friction, damping) = (S::FRICTION, S::DAMPING);
    let zero = R::splat(0.0);
    let n = inp.n;
    let delta = inp.overlap;
    let sqrt_rd = (inp.r_eff * delta).sqrt();
    // Eq. 1a with the secant stiffness of Eq. 2a: Fn = (4/3)E*√R* δ^{3/2}.
    let fn_el = c.k_hertz * sqrt_rd * delta;
    let vn = dot(inp.vrel, n);
    let vt = sub(inp.vrel, scale(n, vn));
    let mut out = ContactOutput {
        fn_elastic: fn_el,
        // Normal elastic energy ∫Fn dδ = (2/5) Fn δ.
        elastic_energy: R::splat(0.4) * fn_el * delta,
        ..Default::default()
    };

    // Dashpot magnitude factor √m* (R*δ)^{1/4} shared by both directions (Eq. 3c).
    let damp_scale = if damping {
        inp.m_eff.sqrt() * sqrt_rd.sqrt()
    } else {
        zero
    };

    // Normal: Eq. 3a, limited so that the total is never attractive.
    let mut fn_tot = fn_el;
    // The dashpot force the last step applied, split along the current normal (for the
    // trapezoidal booking of the dashpots' work; zero when not kept).
    let old_dn = dot(old.damping, n);
    let old_dt = sub(old.damping, scale(n, old_dn));
    if damping {
        let dn = (-c.gamma_n * damp_scale * vn).max(-fn_el);
        fn_tot = fn_el + dn;
        out.damping_power_n = R::splat(-0.5) * (old_dn + dn) * vn;
        out.history.damping = scale(n, dn);
        // Without friction (or while sliding) no shear dashpot acts this step; last step's
        // may have.
        out.damping_power_t = R::splat(-0.5) * dot(old_dt, vt);
    }
    out.fn_total = fn_tot;
    let mut force = scale(n, fn_tot);

    if friction {
        // Keep the stored force in the current contact plane, with its magnitude.
        let shear_old = old.shear;
        let s_mag = norm(shear_old);
        let fs = sub(shear_old, scale(n, dot(shear_old, n)));
        let p_mag = norm(fs);
        let fs_rot = select3(p_mag.gt(zero), scale(fs, s_mag / p_mag), fs);
        // Eq. 1b with Eq. 2b: ΔFs = −ks vt dt, ks = 8G*√(R*δ).
        let ks = c.kt_coef * sqrt_rd;
        let had_ks = R::and(old.ks.gt(zero), ks.gt(zero));
        let s_gain = R::splat(0.5) * s_mag * s_mag * (R::splat(1.0) / ks - R::splat(1.0) / old.ks);
        out.stiffness_energy = R::select(had_ks, s_gain, zero);
        let trial = sub(fs_rot, scale(vt, ks * inp.dt));
        // Eq. 1c: Coulomb limit on the elastic normal force.
        let limit = c.mu * fn_el;
        let f_mag = norm(trial);
        let sliding = f_mag.gt(limit);
        out.sliding = sliding;
        let kept = R::select(f_mag.gt(zero), limit / f_mag, zero);
        let fs = select3(sliding, scale(trial, kept), trial);
        // Energy lost to slip, as the integrator applies it: the slip this step,
        // (trial − Fs)/ks, times the mean of the friction force before and after it
        // ((Fs_rot + Fs)/2, the trapezoid the integrator's kicks apply). In steady sliding
        // it is μFn vt dt; with μFn changing the end force alone, μFn(|Ft| − μFn)/ks, is
        // first order (closure ∝ 1/N, 1.6e-3 at 50 steps per contact in the 40° impact,
        // `bagnold collide --angle-deg 40`), and the spring's shed energy
        // (|Ft|² − (μFn)²)/(2ks) over-counts by ks (vt dt)²/2 per step (5e-2, measured).
        let slip = R::splat(0.5) * dot(add(fs_rot, fs), sub(trial, fs)) / ks;
        out.slip_energy = R::select(sliding, slip, zero);
        let e = out.elastic_energy;
        out.elastic_energy = R::select(ks.gt(zero), e + R::splat(0.5) * dot(fs, fs) / ks, e);
        out.history.shear = fs;
        out.history.ks = ks;
        force = add(force, fs);
        // Eq. 3b: shear dashpot only while the contact sticks.
        if damping {
            let sticks = R::not(sliding);
            let ct = c.gamma_t * damp_scale;
            force = select3(sticks, sub(force, scale(vt, ct)), force);
            // The shear dashpot's force, −ct vt while sticking, with last step's, on vt.
            let ds = select3(sticks, scale(vt, -ct), [zero; 3]);
            out.damping_power_t = R::splat(-0.5) * dot(add(old_dt, ds), vt);
            out.history.damping = add(out.history.damping, ds);
        }
    }
    out.force = force;
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::contact::material::{Material, PairCoeffs};

    fn coeffs() -> PairCoeffs {
        let m = Material::seed_polystyrene();
        PairCoeffs::mix(&m, &m).unwrap()
    }

    fn input(vrel: [f64; 3]) -> ContactInput {
        ContactInput {
            n: [0.0, 0.0, 1.0],
            overlap: 1e-5,
            r_eff: 0.01,
            m_eff: 0.01,
            vrel,
            dt: 1e-6,
        }
    }

    #[test]
    fn normal_force_is_hertz() {
        let c = coeffs();
        let out = hertz_mindlin::<true, true>(&c, &input([0.0; 3]), ShearState::default());
        let want = c.k_hertz * (0.01f64).sqrt() * (1e-5f64).powf(1.5);
        assert!(((out.force[2] - want) / want).abs() < 1e-14);
    }

    #[test]
    fn normal_force_never_attractive() {
        let c = coeffs();
        // Fast separation: the dashpot would pull; the cap keeps the total at zero.
        let out = hertz_mindlin::<false, true>(&c, &input([0.0, 0.0, 1e3]), ShearState::default());
        assert_eq!(out.fn_total, 0.0);
        assert!(out.force[2].abs() < 1e-12);
    }

    #[test]
    fn sliding_caps_shear_and_drops_shear_dashpot() {
        let c = coeffs();
        let inp = input([10.0, 0.0, 0.0]);
        let big = ShearState {
            shear: [-1e6, 0.0, 0.0],
            ks: 0.0,
            damping: [0.0; 3],
        };
        let out = hertz_mindlin::<true, true>(&c, &inp, big);
        assert!(out.sliding);
        let limit = c.mu * out.fn_elastic;
        assert!((norm(out.history.shear) - limit).abs() < 1e-12 * limit);
        assert!((out.force[0] - out.history.shear[0]).abs() < 1e-15);
        assert_eq!(out.damping_power_t, 0.0);
    }

    #[test]
    fn stored_shear_is_rotated_into_plane_keeping_magnitude() {
        let c = coeffs();
        let mut inp = input([0.0; 3]);
        let t = 0.1f64;
        inp.n = [t.sin(), 0.0, t.cos()];
        let old = ShearState {
            shear: [1e-3, 0.0, 0.0],
            ks: 0.0,
            damping: [0.0; 3],
        };
        let out = hertz_mindlin::<true, false>(&c, &inp, old);
        assert!(dot(out.history.shear, inp.n).abs() < 1e-18);
        assert!((norm(out.history.shear) - 1e-3).abs() < 1e-15);
    }
}
