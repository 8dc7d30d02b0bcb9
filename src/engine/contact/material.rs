//! Materials and the per-pair coefficients of the contact law.
//!
//! Coefficient parsing and mixing live here, apart from the force math in
//! [`crate::engine::contact`]: a [`PairTable`] is computed once per simulation from the material
//! list, and the pair loop only reads it.

use crate::engine::contact::calibration;
use crate::error::{Error, Result};

/// Which stiffness the seed paper's Eq. 3c dashpot uses for `k`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DampingStiffness {
    /// kn = dF/dδ = 2 E* √(R* δ), the derivative of Hertz's F = (4/3) E* √R* δ^{3/2}
    /// (Johnson 1985, *Contact Mechanics*, ch. 4): 1.5 × the secant stiffness.
    Tangent,
    /// Kn = F/δ = (4/3) E* √(R* δ), the paper's Eq. 2a.
    Secant,
}

/// How the viscous damping ratio β of Eq. 3c is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case", tag = "mode")]
pub enum Damping {
    /// β solved so that a head-on collision under this law, no-tension rule included,
    /// rebounds with exactly ε (at every impact speed: Hertz with a δ^{1/4} dashpot is
    /// velocity independent). The dashpot uses the tangent stiffness.
    Restitution,
    /// β = −ln ε / √(π² + ln² ε), the linear-spring formula printed as the paper's Eq. 3c,
    /// with the stiffness k named here.
    SeedFormula {
        /// Which stiffness the formula uses.
        stiffness: DampingStiffness,
    },
}

/// [`Damping`] in a checkpoint: the `mode`-tagged form of its own serde needs a
/// self-describing format, which a checkpoint's binary payload is not.
mod damping_untagged {
    use super::{Damping, DampingStiffness};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    enum Plain {
        Restitution,
        SeedFormula(DampingStiffness),
    }

    pub(super) fn serialize<S: Serializer>(d: &Damping, s: S) -> Result<S::Ok, S::Error> {
        match *d {
            Damping::Restitution => Plain::Restitution,
            Damping::SeedFormula { stiffness } => Plain::SeedFormula(stiffness),
        }
        .serialize(s)
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Damping, D::Error> {
        Ok(match Plain::deserialize(d)? {
            Plain::Restitution => Damping::Restitution,
            Plain::SeedFormula(stiffness) => Damping::SeedFormula { stiffness },
        })
    }
}

impl Damping {
    /// Factor s in k_d = s E* √(R* δ).
    pub fn stiffness_factor(self) -> f64 {
        match self {
            Damping::Restitution
            | Damping::SeedFormula {
                stiffness: DampingStiffness::Tangent,
            } => 2.0,
            Damping::SeedFormula {
                stiffness: DampingStiffness::Secant,
            } => 4.0 / 3.0,
        }
    }

    /// The damping ratio β for restitution ε.
    pub fn beta(self, restitution: f64) -> Result<f64> {
        match self {
            Damping::Restitution => calibration::beta_for_restitution(restitution),
            Damping::SeedFormula { .. } => Ok(calibration::linear_beta(restitution)),
        }
    }
}

/// A material. The seed paper's Table 1 is [`Material::seed_polystyrene`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Material {
    /// Young's modulus E (Pa).
    pub young_pa: f64,
    /// Poisson's ratio ν.
    pub poisson: f64,
    /// Density (kg/m³).
    pub density_kg_m3: f64,
    /// Friction coefficient μ.
    pub friction: f64,
    /// Coefficient of restitution the damping is set for.
    pub restitution: f64,
    /// How the damping coefficient follows from the restitution.
    #[serde(with = "damping_untagged")]
    pub damping: Damping,
    /// A rigid body (a wall): infinite modulus in the effective-moduli sums.
    pub rigid: bool,
}

impl Material {
    /// Paper Table 1: ρp 1095 kg/m³, E 3.25e9 Pa, ν 0.34, μ 0.6, ε 0.75.
    pub fn seed_polystyrene() -> Self {
        Self {
            young_pa: 3.25e9,
            poisson: 0.34,
            density_kg_m3: 1095.0,
            friction: 0.6,
            restitution: 0.75,
            damping: Damping::Restitution,
            rigid: false,
        }
    }

    /// A rigid flat wall with the friction and restitution of the material it meets.
    pub fn rigid_wall_for(m: &Material) -> Self {
        Self { rigid: true, ..*m }
    }

    /// Shear modulus G = E / (2 (1 + ν)) (Pa).
    pub fn shear_modulus_pa(&self) -> f64 {
        self.young_pa / (2.0 * (1.0 + self.poisson))
    }

    /// Refuse values outside their physical range, naming the field.
    pub fn validate(&self, what: &str) -> Result<()> {
        let bad = |field: &str, value: f64, allowed: &str| {
            Err(Error::invalid(format!("{what}.{field}"), value, allowed))
        };
        if !(self.young_pa.is_finite() && self.young_pa > 0.0) {
            return bad("young_pa", self.young_pa, "a finite modulus > 0 Pa");
        }
        if !(self.poisson > -1.0 && self.poisson < 0.5) {
            return bad("poisson", self.poisson, "(-1, 0.5)");
        }
        if !(self.density_kg_m3.is_finite() && self.density_kg_m3 > 0.0) {
            return bad("density_kg_m3", self.density_kg_m3, "a finite density > 0");
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return bad("friction", self.friction, "a finite coefficient >= 0");
        }
        if !(self.restitution > 0.0 && self.restitution <= 1.0) {
            return bad("restitution", self.restitution, "(0, 1]");
        }
        Ok(())
    }
}

/// Coefficients of the contact law for one pair of materials, precomputed.
///
/// With R* = R1R2/(R1+R2) and m* = m1m2/(m1+m2) known per contact:
/// - Hertz normal force (paper Eq. 1a, 2a): Fn = `k_hertz` √R* δ^{3/2}, `k_hertz` = (4/3) E*;
/// - Mindlin tangent shear stiffness (paper Eq. 2b): kt = `kt_coef` √(R* δ), `kt_coef` = 8 G*;
/// - dashpots (paper Eq. 3c, C = 2β√(m k)): Cn = `gamma_n` √m* (R*δ)^{1/4} with
///   `gamma_n` = 2β√(s E*), Ct = `gamma_t` √m* (R*δ)^{1/4} with `gamma_t` = 2β√(8 G*).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairCoeffs {
    /// Effective Young modulus E* (Pa).
    pub e_star: f64,
    /// Effective shear modulus G* (Pa).
    pub g_star: f64,
    /// Hertz stiffness prefactor.
    pub k_hertz: f64,
    /// Mindlin tangential stiffness prefactor.
    pub kt_coef: f64,
    /// Friction coefficient of the pair.
    pub mu: f64,
    /// Damping ratio β.
    pub beta: f64,
    /// Normal damping prefactor.
    pub gamma_n: f64,
    /// Tangential damping prefactor.
    pub gamma_t: f64,
}

impl PairCoeffs {
    /// Mix two materials (Johnson 1985, *Contact Mechanics*, ch. 4 and 7; Mindlin &
    /// Deresiewicz 1953):
    /// 1/E* = (1−ν1²)/E1 + (1−ν2²)/E2, 1/G* = (2−ν1)/G1 + (2−ν2)/G2, a rigid body adding
    /// nothing. For identical spheres these reduce to the paper's Eq. 2 with
    /// R̃ = 2R*, ⟨G⟩ = G, ⟨ν⟩ = ν. μ and ε of unlike materials mix by geometric mean.
    pub fn mix(a: &Material, b: &Material) -> Result<Self> {
        if a.rigid && b.rigid {
            return Err(Error::Config(
                "a contact between two rigid materials has no compliance".into(),
            ));
        }
        if a.damping != b.damping && !(a.rigid || b.rigid) {
            return Err(Error::Config(format!(
                "materials in contact use different damping modes ({:?} and {:?}); choose one",
                a.damping, b.damping
            )));
        }
        let damping = if a.rigid { b.damping } else { a.damping };
        let inv_e = |m: &Material| {
            if m.rigid {
                0.0
            } else {
                (1.0 - m.poisson * m.poisson) / m.young_pa
            }
        };
        let inv_g = |m: &Material| {
            if m.rigid {
                0.0
            } else {
                (2.0 - m.poisson) / m.shear_modulus_pa()
            }
        };
        let e_star = 1.0 / (inv_e(a) + inv_e(b));
        let g_star = 1.0 / (inv_g(a) + inv_g(b));
        let mu = (a.friction * b.friction).sqrt();
        let eps = (a.restitution * b.restitution).sqrt();
        let beta = damping.beta(eps)?;
        let s = damping.stiffness_factor();
        Ok(Self {
            e_star,
            g_star,
            k_hertz: 4.0 / 3.0 * e_star,
            kt_coef: 8.0 * g_star,
            mu,
            beta,
            gamma_n: 2.0 * beta * (s * e_star).sqrt(),
            gamma_t: 2.0 * beta * (8.0 * g_star).sqrt(),
        })
    }
}

/// Pair coefficients for every ordered pair of materials.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairTable {
    n: usize,
    coeffs: Vec<Option<PairCoeffs>>,
}

impl PairTable {
    /// The coefficients of every pair of `materials`.
    pub fn new(materials: &[Material]) -> Result<Self> {
        let n = materials.len();
        let mut coeffs = Vec::with_capacity(n * n);
        for a in materials {
            for b in materials {
                coeffs.push(if a.rigid && b.rigid {
                    None
                } else {
                    Some(PairCoeffs::mix(a, b)?)
                });
            }
        }
        Ok(Self { n, coeffs })
    }

    /// Coefficients of materials a and b. A rigid–rigid pair has none: it cannot occur,
    /// since `Simulation::new` refuses particles of a rigid material and walls meet only
    /// particles; asking for one is a bug of the caller, and panics.
    #[inline]
    pub fn get(&self, a: u16, b: u16) -> &PairCoeffs {
        self.coeffs[a as usize * self.n + b as usize]
            .as_ref()
            .expect("rigid-rigid pair")
    }

    /// Switch the dashpots of the pair (a, b) off, both orders (β = γn = γt = 0): those
    /// contacts are elastic, the rest keep their damping. For a scene's variant (the shear
    /// cell's undamped platforms); an index out of range is refused by name.
    pub fn undamp(&mut self, a: u16, b: u16) -> Result<()> {
        for (x, y) in [(a, b), (b, a)] {
            let (x, y) = (x as usize, y as usize);
            if x >= self.n || y >= self.n {
                return Err(Error::invalid(
                    "material pair",
                    format!("({x}, {y})"),
                    &format!("indices below the {} materials", self.n),
                ));
            }
            if let Some(c) = self.coeffs[x * self.n + y].as_mut() {
                c.beta = 0.0;
                c.gamma_n = 0.0;
                c.gamma_t = 0.0;
            }
        }
        Ok(())
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.n
    }

    /// No materials.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_spheres_reduce_to_paper_eq2() {
        // Paper Eq. 2a: Fn = 2G√(2R̃)/(3(1−ν)) δ^{3/2} with R̃ = 2R*, so per √R* the
        // prefactor is 4G/(3(1−ν)); Eq. 2b: ks = 4G√(R*δ)/(2−ν).
        let m = Material::seed_polystyrene();
        let c = PairCoeffs::mix(&m, &m).unwrap();
        let g = m.shear_modulus_pa();
        let nu = m.poisson;
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!(rel(c.k_hertz, 4.0 * g / (3.0 * (1.0 - nu))) < 1e-14);
        assert!(rel(c.kt_coef, 4.0 * g / (2.0 - nu)) < 1e-14);
        // kt/kn = 8G*/(2E*) = 2(1−ν)/(2−ν) for one material (Mindlin 1949), kn = 2E*√(R*δ).
        assert!(rel(c.kt_coef / (2.0 * c.e_star), 2.0 * (1.0 - nu) / (2.0 - nu)) < 1e-14);
    }

    #[test]
    fn rigid_wall_uses_single_sphere_modulus() {
        let m = Material::seed_polystyrene();
        let w = Material::rigid_wall_for(&m);
        let c = PairCoeffs::mix(&m, &w).unwrap();
        let e = m.young_pa / (1.0 - m.poisson * m.poisson);
        assert!(((c.e_star - e) / e).abs() < 1e-14);
    }

    #[test]
    fn validation_names_the_field() {
        let mut m = Material::seed_polystyrene();
        m.poisson = 0.5;
        let msg = m.validate("material").unwrap_err().to_string();
        assert!(
            msg.contains("material.poisson") && msg.contains("0.5"),
            "{msg}"
        );
    }
}
