//! Local mean flow in a measurement region: a least-squares velocity gradient and the
//! kinetic stress of the fluctuations about it.
//!
//! The seed paper reads its shear rate from a "measurement sphere" (paper §2). Here the
//! particles in the region fit an affine field `v(x) = v0 + L (x − xc)` by weighted
//! least squares, `L[i][j] = ∂v_i/∂x_j`, and the fluctuation of particle p is
//! `v'_p = v_p − v(x_p)`.
//!
//! Sources:
//! - Least squares by Householder QR with column pivoting, and its sensitivity
//!   (round-off amplified by κ² through the residual): Golub & Van Loan, *Matrix
//!   Computations*, 4th ed., §5.3–5.4. The factorisation is faer's `ColPivQr`.
//! - Kinetic ("streaming") stress `σ_k = (1/V) Σ m_p v'_p ⊗ v'_p`, the momentum flux
//!   carried by the velocity fluctuations: C. S. Campbell, "Rapid granular flows",
//!   Annu. Rev. Fluid Mech. 22 (1990) 57–92. Fluctuations are taken about the local
//!   mean flow, as in the plane-shear study of Da Cruz et al. (2005) that the seed
//!   paper cites.
//!
//! Everything is in SI: m, m/s, 1/s, kg, m³, Pa.

use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use std::fmt;

/// Positions are centred on their weighted centroid and scaled by their RMS spread
/// before the fit, so the columns of the design matrix are dimensionless and of norm
/// ≤ 1. The fit is refused when the smallest diagonal of the pivoted R falls below
/// this fraction of the largest, i.e. condition number above ~1e6: the round-off
/// amplification ε·κ² ≈ 2e-4 there, beyond which the gradient is not trustworthy.
const MIN_INVERSE_CONDITION: f64 = 1e-6;

/// An affine fit `v(x) = mean_velocity + grad · (x − center_m)` to particle velocities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityGradient {
    /// The point the fit is expanded about, m.
    pub center_m: [f64; 3],
    /// Fitted velocity at `center_m`, m/s. Equals the weighted mean velocity when
    /// `center_m` is the weighted centroid of the positions.
    pub mean_velocity: [f64; 3],
    /// `grad[i][j] = ∂v_i/∂x_j`, 1/s.
    pub grad: [[f64; 3]; 3],
    /// Weighted RMS length of the residual vectors, `√(Σ w |v'|² / Σ w)`, m/s. Biased low
    /// by √((n − 4)/n) as an estimate of the scatter, since the fit uses 4 parameters
    /// per component.
    pub residual_rms: f64,
    /// Number of particles used (those with weight > 0).
    pub n: usize,
}

impl VelocityGradient {
    /// Shear rate of the paper's plane shear flow (x along the flow, z across it):
    /// `|∂v_x/∂z|`, 1/s.
    pub fn shear_rate_xz(&self) -> f64 {
        self.grad[0][2].abs()
    }

    /// The fitted mean velocity at `x_m`, m/s.
    pub fn velocity_at(&self, x_m: [f64; 3]) -> [f64; 3] {
        let dx = sub(x_m, self.center_m);
        std::array::from_fn(|i| {
            self.mean_velocity[i] + (0..3).map(|j| self.grad[i][j] * dx[j]).sum::<f64>()
        })
    }

    /// Strain-rate tensor, the symmetric part `(L + Lᵀ)/2`, 1/s.
    pub fn strain_rate(&self) -> [[f64; 3]; 3] {
        std::array::from_fn(|i| std::array::from_fn(|j| 0.5 * (self.grad[i][j] + self.grad[j][i])))
    }
}

/// Why a velocity-gradient fit or a kinetic stress was refused.
#[derive(Debug, Clone, PartialEq)]
pub enum VelocityGradientError {
    /// An input outside its allowed range (fields mirror bagnold's `Error::Invalid`).
    Invalid {
        field: String,
        value: String,
        allowed: String,
    },
    /// Fewer than the 4 particles with weight > 0 that an affine fit needs.
    TooFewPoints { n_used: usize },
    /// The weighted positions are (nearly) coplanar, collinear or coincident, so some
    /// gradient component is undetermined. `inverse_condition` is the ratio of the
    /// smallest to largest pivot of the scaled design matrix.
    Degenerate { inverse_condition: f64 },
}

impl fmt::Display for VelocityGradientError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Invalid {
                field,
                value,
                allowed,
            } => write!(f, "invalid {field} = {value}: allowed {allowed}"),
            Self::TooFewPoints { n_used } => write!(
                f,
                "velocity-gradient fit has {n_used} particles with weight > 0; it needs at \
                 least 4: enlarge the measurement region"
            ),
            Self::Degenerate { inverse_condition } => write!(
                f,
                "particle positions are (nearly) coplanar or collinear (inverse condition \
                 {inverse_condition:.3e} < {MIN_INVERSE_CONDITION:e}); the gradient normal to \
                 them is undetermined: enlarge the measurement region"
            ),
        }
    }
}

impl std::error::Error for VelocityGradientError {}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm2(a: [f64; 3]) -> f64 {
    a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
}

fn invalid(field: String, value: impl fmt::Display, allowed: &str) -> VelocityGradientError {
    VelocityGradientError::Invalid {
        field,
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

fn check_len(name: &str, len: usize, n: usize) -> Result<(), VelocityGradientError> {
    if len == n {
        return Ok(());
    }
    let allowed = format!("one entry per particle ({n}, the length of positions_m)");
    Err(invalid(format!("{name}.len()"), len, &allowed))
}

fn check_finite_vectors(name: &str, v: &[[f64; 3]]) -> Result<(), VelocityGradientError> {
    for (p, row) in v.iter().enumerate() {
        if let Some(k) = row.iter().position(|x| !x.is_finite()) {
            return Err(invalid(format!("{name}[{p}][{k}]"), row[k], "finite"));
        }
    }
    Ok(())
}

/// Each entry finite and within `[0, max]`.
fn check_range(
    name: &str,
    v: &[f64],
    max: f64,
    allowed: &str,
) -> Result<(), VelocityGradientError> {
    match v
        .iter()
        .position(|x| !(x.is_finite() && (0.0..=max).contains(x)))
    {
        Some(p) => Err(invalid(format!("{name}[{p}]"), v[p], allowed)),
        None => Ok(()),
    }
}

/// Weighted least-squares fit of `v(x) = v0 + L (x − center_m)` to the particles.
///
/// `weights` (≥ 0, e.g. each particle's volume inside the region) default to 1;
/// particles of weight 0 are ignored. Errors: [`VelocityGradientError::Invalid`] for
/// mismatched lengths, non-finite values or negative weights,
/// [`VelocityGradientError::TooFewPoints`] below 4 weighted particles, and
/// [`VelocityGradientError::Degenerate`] when the positions do not span 3D.
pub fn fit_velocity_gradient(
    positions_m: &[[f64; 3]],
    velocities_m_per_s: &[[f64; 3]],
    weights: Option<&[f64]>,
    center_m: [f64; 3],
) -> Result<VelocityGradient, VelocityGradientError> {
    let n_all = positions_m.len();
    check_len("velocities_m_per_s", velocities_m_per_s.len(), n_all)?;
    check_finite_vectors("positions_m", positions_m)?;
    check_finite_vectors("velocities_m_per_s", velocities_m_per_s)?;
    check_finite_vectors("center_m", &[center_m])?;
    if let Some(w) = weights {
        check_len("weights", w.len(), n_all)?;
        check_range("weights", w, f64::MAX, "finite and >= 0")?;
    }
    let weight = |p: usize| weights.map_or(1.0, |w| w[p]);
    let used: Vec<usize> = (0..n_all).filter(|&p| weight(p) > 0.0).collect();
    let n = used.len();
    if n < 4 {
        return Err(VelocityGradientError::TooFewPoints { n_used: n });
    }

    // Centre on the weighted centroid and scale by the RMS spread (see
    // MIN_INVERSE_CONDITION); rows carry √(w/W) so the QR minimises Σ w |v'|².
    let total_weight: f64 = used.iter().map(|&p| weight(p)).sum();
    let centroid_m: [f64; 3] = std::array::from_fn(|k| {
        used.iter()
            .map(|&p| weight(p) * positions_m[p][k])
            .sum::<f64>()
            / total_weight
    });
    let offset = |p: usize| sub(positions_m[p], centroid_m);
    let spread_sq: f64 = used.iter().map(|&p| weight(p) * norm2(offset(p))).sum();
    let spread_m = (spread_sq / total_weight).sqrt();
    if !(spread_m.is_finite() && spread_m > 0.0) {
        return Err(VelocityGradientError::Degenerate {
            inverse_condition: 0.0,
        });
    }
    let row_scale: Vec<f64> = used
        .iter()
        .map(|&p| (weight(p) / total_weight).sqrt())
        .collect();
    let design = Mat::from_fn(n, 4, |r, c| match c {
        0 => row_scale[r],
        _ => row_scale[r] * offset(used[r])[c - 1] / spread_m,
    });
    let rhs = Mat::from_fn(n, 3, |r, c| row_scale[r] * velocities_m_per_s[used[r]][c]);

    let qr = design.col_piv_qr();
    let r_factor = qr.thin_R();
    let pivots: Vec<f64> = (0..4).map(|k| r_factor[(k, k)].abs()).collect();
    let largest = pivots.iter().fold(0.0_f64, |a, &b| a.max(b));
    let inverse_condition = pivots.iter().fold(f64::INFINITY, |a, &b| a.min(b)) / largest;
    if inverse_condition.is_nan() || inverse_condition < MIN_INVERSE_CONDITION {
        return Err(VelocityGradientError::Degenerate { inverse_condition });
    }
    // Row 0: velocity at the centroid; rows 1..4: ∂v/∂x_j times the spread.
    let coef = qr.solve_lstsq(&rhs);
    let grad: [[f64; 3]; 3] =
        std::array::from_fn(|i| std::array::from_fn(|j| coef[(1 + j, i)] / spread_m));
    let shift_m = sub(center_m, centroid_m);
    let mean_velocity = std::array::from_fn(|i| {
        coef[(0, i)] + (0..3).map(|j| grad[i][j] * shift_m[j]).sum::<f64>()
    });
    let mut fit = VelocityGradient {
        center_m,
        mean_velocity,
        grad,
        residual_rms: 0.0,
        n,
    };
    let residual = |p: usize| sub(velocities_m_per_s[p], fit.velocity_at(positions_m[p]));
    let squared_residual: f64 = used.iter().map(|&p| weight(p) * norm2(residual(p))).sum();
    fit.residual_rms = (squared_residual / total_weight).sqrt();
    Ok(fit)
}

/// Kinetic stress of the fluctuations about the fitted mean flow, Pa:
/// `σ_ij = (1/V) Σ_p f_p m_p v'_i v'_j` with `v'_p = v_p − fit.velocity_at(x_p)`
/// (Campbell 1990).
///
/// `volume_fractions` (each in [0, 1], e.g. the fraction of the particle's volume
/// inside the region) default to 1. Sign: compression positive, the convention of
/// granular mechanics, so the tensor is positive semi-definite.
pub fn fluctuation_kinetic_stress(
    positions_m: &[[f64; 3]],
    velocities_m_per_s: &[[f64; 3]],
    masses_kg: &[f64],
    volume_fractions: Option<&[f64]>,
    fit: &VelocityGradient,
    region_volume_m3: f64,
) -> Result<[[f64; 3]; 3], VelocityGradientError> {
    let n = positions_m.len();
    check_len("velocities_m_per_s", velocities_m_per_s.len(), n)?;
    check_len("masses_kg", masses_kg.len(), n)?;
    check_finite_vectors("positions_m", positions_m)?;
    check_finite_vectors("velocities_m_per_s", velocities_m_per_s)?;
    check_range("masses_kg", masses_kg, f64::MAX, "finite and >= 0")?;
    if let Some(f) = volume_fractions {
        check_len("volume_fractions", f.len(), n)?;
        check_range("volume_fractions", f, 1.0, "within [0, 1]")?;
    }
    if !(region_volume_m3.is_finite() && region_volume_m3 > 0.0) {
        let field = "region_volume_m3".to_string();
        return Err(invalid(field, region_volume_m3, "finite and > 0"));
    }
    let mut stress_pa = [[0.0; 3]; 3];
    for p in 0..n {
        let share = volume_fractions.map_or(1.0, |f| f[p]) * masses_kg[p] / region_volume_m3;
        let u = sub(velocities_m_per_s[p], fit.velocity_at(positions_m[p]));
        for i in 0..3 {
            for j in i..3 {
                stress_pa[i][j] += share * u[i] * u[j];
            }
        }
    }
    // Mirror the upper triangle so the tensor is symmetric to the bit.
    Ok(std::array::from_fn(|i| {
        std::array::from_fn(|j| stress_pa[i.min(j)][i.max(j)])
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::engine::rng::Rng;

    /// A point uniform in the ball of centre `c` and radius `r` (rejection sampling).
    fn in_ball(rng: &mut Rng, c: [f64; 3], r: f64) -> [f64; 3] {
        loop {
            let p: [f64; 3] = std::array::from_fn(|_| 2.0 * rng.uniform() - 1.0);
            if p.iter().map(|x| x * x).sum::<f64>() <= 1.0 {
                return std::array::from_fn(|k| c[k] + r * p[k]);
            }
        }
    }

    const C: [f64; 3] = [0.4, 0.2, 0.3]; // region centre, m
    const RM: f64 = 0.12; // region radius, m
    const V0: [f64; 3] = [1.5, -0.3, 0.05];
    const L: [[f64; 3]; 3] = [[0.2, -1.0, 25.0], [3.0, 0.5, -2.0], [0.7, 4.0, -0.7]];

    const FIELD: VelocityGradient = VelocityGradient {
        center_m: C,
        mean_velocity: V0,
        grad: L,
        residual_rms: 0.0,
        n: 0,
    };

    fn affine(x: [f64; 3]) -> [f64; 3] {
        FIELD.velocity_at(x)
    }

    fn max_abs_diff(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
        a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    fn fit(x: &[[f64; 3]], v: &[[f64; 3]], w: Option<&[f64]>) -> VelocityGradient {
        fit_velocity_gradient(x, v, w, C).expect("well-posed test fit")
    }

    #[test]
    fn affine_field_is_recovered_exactly() {
        // Tolerance 1e-10 relative to |L|max = 25 1/s and |v0|: the data are exactly
        // affine, so only round-off (~1e-16 times the condition number of the scaled
        // design, here < 10) separates fit and truth.
        let mut rng = Rng::new(1);
        let mut x: Vec<[f64; 3]> = (0..60).map(|_| in_ball(&mut rng, C, RM)).collect();
        let mut v: Vec<[f64; 3]> = x.iter().map(|&p| affine(p)).collect();
        let mut w: Vec<f64> = (0..60).map(|_| rng.uniform()).collect();
        // A wild outlier of weight 0 must not count: n stays 60.
        x.push(C);
        v.push([1e3, -1e3, 1e3]);
        w.push(0.0);
        for (x, v, weights) in [(&x[..60], &v[..60], None), (&x[..], &v[..], Some(&w[..]))] {
            let f = fit(x, v, weights);
            assert!(max_abs_diff(&f.grad, &L) < 1e-10 * 25.0, "{:?}", f.grad);
            assert!(max_abs_diff(&[f.mean_velocity], &[V0]) < 1e-10 * 1.5);
            assert!(f.residual_rms < 1e-10 * 1.5 && f.n == 60);
            assert!((f.shear_rate_xz() - 25.0).abs() < 1e-10 * 25.0);
        }
        // Expanding about another point moves v0 along the field, not L.
        let g = fit_velocity_gradient(&x[..60], &v[..60], None, [0.0; 3]).expect("well-posed");
        assert!(max_abs_diff(&g.grad, &L) < 1e-10 * 25.0);
        assert!(max_abs_diff(&[g.mean_velocity], &[affine([0.0; 3])]) < 1e-10 * 25.0);
        let d = g.strain_rate();
        assert!((d[0][2] - 0.5 * (25.0 + 0.7)).abs() < 1e-10 * 25.0 && d[0][2] == d[2][0]);
    }

    /// Inverse of a small symmetric positive-definite matrix by Gauss–Jordan elimination,
    /// independent of faer, for the predicted covariance σ² (AᵀA)⁻¹.
    fn inverse4(mut a: [[f64; 4]; 4]) -> [[f64; 4]; 4] {
        let mut inv: [[f64; 4]; 4] =
            std::array::from_fn(|i| std::array::from_fn(|j| f64::from(u8::from(i == j))));
        for col in 0..4 {
            let pivot = a[col][col];
            for j in 0..4 {
                a[col][j] /= pivot;
                inv[col][j] /= pivot;
            }
            for row in (0..4).filter(|&r| r != col) {
                let factor = a[row][col];
                for j in 0..4 {
                    a[row][j] -= factor * a[col][j];
                    inv[row][j] -= factor * inv[col][j];
                }
            }
        }
        inv
    }

    /// Standard deviations of the least-squares coefficients [v0, ∂/∂x, ∂/∂y, ∂/∂z] for
    /// i.i.d. noise of standard deviation `sigma` on each velocity component.
    fn coefficient_sd(x: &[[f64; 3]], sigma: f64) -> [f64; 4] {
        let row = |p: &[f64; 3]| [1.0, p[0] - C[0], p[1] - C[1], p[2] - C[2]];
        let ata = std::array::from_fn(|i| {
            std::array::from_fn(|j| x.iter().map(|p| row(p)[i] * row(p)[j]).sum::<f64>())
        });
        let cov = inverse4(ata);
        std::array::from_fn(|k| sigma * cov[k][k].sqrt())
    }

    #[test]
    fn noisy_field_is_recovered_within_its_standard_error() {
        // v = affine + N(0, σ²) per component. The least-squares estimate is unbiased
        // with covariance σ² (AᵀA)⁻¹, so every one of the 12 coefficients lies within
        // 5 standard deviations except with probability ≈ 12 × 5.7e-7.
        let (n, sigma) = (2000, 0.02);
        let mut rng = Rng::new(3);
        let x: Vec<[f64; 3]> = (0..n).map(|_| in_ball(&mut rng, C, RM)).collect();
        let v: Vec<[f64; 3]> = x
            .iter()
            .map(|&p| affine(p).map(|vi| vi + sigma * rng.normal()))
            .collect();
        let f = fit(&x, &v, None);
        let sd = coefficient_sd(&x, sigma);
        for i in 0..3 {
            assert!((f.mean_velocity[i] - V0[i]).abs() < 5.0 * sd[0]);
            for j in 0..3 {
                let err = f.grad[i][j] - L[i][j];
                assert!(
                    err.abs() < 5.0 * sd[1 + j],
                    "L[{i}][{j}] off by {err}, sd {}",
                    sd[1 + j]
                );
            }
        }
        // Σ|v'|² ~ σ² χ² with 3(n − 4) degrees of freedom: mean 3σ²(n − 4), relative
        // standard deviation √(2 / (3(n − 4))) = 1.8%; allow 5 of those.
        let ratio = f.residual_rms.powi(2) * n as f64 / (3.0 * sigma * sigma * (n - 4) as f64);
        assert!(
            (ratio - 1.0).abs() < 5.0 * (2.0 / (3.0 * (n - 4) as f64)).sqrt(),
            "{ratio}"
        );
    }

    #[test]
    fn shear_rate_error_is_calibrated_over_replicas() {
        // Over 400 noise replicas on fixed positions, z = (γ̂ − γ)/sd is N(0, 1): its
        // mean has sd 1/√400 = 0.05 and its mean square has sd √(2/400) = 0.071.
        // Bounds of 4 of those catch a biased or mis-scaled estimator.
        let (n, sigma, replicas) = (200, 0.05, 400);
        let mut rng = Rng::new(4);
        let x: Vec<[f64; 3]> = (0..n).map(|_| in_ball(&mut rng, C, RM)).collect();
        let sd = coefficient_sd(&x, sigma)[3];
        let z: Vec<f64> = (0..replicas)
            .map(|_| {
                let v: Vec<[f64; 3]> = x
                    .iter()
                    .map(|&p| affine(p).map(|vi| vi + sigma * rng.normal()))
                    .collect();
                (fit(&x, &v, None).grad[0][2] - L[0][2]) / sd
            })
            .collect();
        let mean = z.iter().sum::<f64>() / replicas as f64;
        let mean_square = z.iter().map(|z| z * z).sum::<f64>() / replicas as f64;
        assert!(mean.abs() < 4.0 * 0.05, "{mean}");
        assert!((mean_square - 1.0).abs() < 4.0 * 0.071, "{mean_square}");
    }

    #[test]
    fn degenerate_input_is_an_error_not_a_panic() {
        let mut rng = Rng::new(5);
        let cloud: Vec<[f64; 3]> = (0..50).map(|_| in_ball(&mut rng, C, RM)).collect();
        let v = vec![[0.0; 3]; 50];
        let err = |x: &[[f64; 3]]| fit_velocity_gradient(x, &v[..x.len()], None, C).err();
        assert_eq!(
            err(&cloud[..3]),
            Some(VelocityGradientError::TooFewPoints { n_used: 3 })
        );
        // A tilted plane, a line and a single point do not span 3D.
        let plane: Vec<[f64; 3]> = cloud
            .iter()
            .map(|p| [p[0], p[1], 0.3 * p[0] - p[1]])
            .collect();
        let line: Vec<[f64; 3]> = cloud.iter().map(|p| [p[0], 2.0 * p[0], -p[0]]).collect();
        let point = vec![C; 50];
        // A slab 1e-9 of its width thick is numerically a plane; 1e-3 is still fine.
        let thin = |t: f64| -> Vec<[f64; 3]> {
            cloud
                .iter()
                .map(|p| [p[0], p[1], C[2] + t * (p[2] - C[2])])
                .collect()
        };
        for bad in [&plane, &line, &point, &thin(1e-9)] {
            let e = err(bad);
            assert!(
                matches!(e, Some(VelocityGradientError::Degenerate { .. })),
                "{e:?}"
            );
            assert!(e
                .map(|e| e.to_string())
                .unwrap_or_default()
                .contains("coplanar"));
        }
        assert_eq!(err(&thin(1e-3)), None);
        // Weights that leave fewer than 4 particles.
        let w: Vec<f64> = (0..50).map(|p| if p < 3 { 1.0 } else { 0.0 }).collect();
        let few = fit_velocity_gradient(&cloud, &v, Some(&w), C).err();
        assert_eq!(few, Some(VelocityGradientError::TooFewPoints { n_used: 3 }));
    }

    #[test]
    fn invalid_input_names_the_field() {
        let x = [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let v = [[0.0; 3]; 4];
        let mut nan = x;
        nan[2][1] = f64::NAN;
        let f = fit_velocity_gradient(&x, &v, None, C).expect("a tetrahedron is well-posed");
        let stress = |m: &[f64], frac: Option<&[f64]>, vol: f64| {
            fluctuation_kinetic_stress(&x, &v, m, frac, &f, vol).map(|_| ())
        };
        let fit = |x: &[[f64; 3]], v: &[[f64; 3]], w: Option<&[f64]>| {
            fit_velocity_gradient(x, v, w, C).map(|_| ())
        };
        let cases = [
            (fit(&x, &v[..3], None), "velocities_m_per_s.len()"),
            (fit(&x, &v, Some(&[1.0; 3])), "weights.len()"),
            (fit(&x, &v, Some(&[1.0, -1.0, 1.0, 1.0])), "weights[1]"),
            (fit(&nan, &v, None), "positions_m[2][1]"),
            (stress(&[1.0; 3], None, 1.0), "masses_kg.len()"),
            (stress(&[1.0; 4], None, 0.0), "region_volume_m3"),
            (
                stress(&[1.0, 1.0, f64::NAN, 1.0], None, 1.0),
                "masses_kg[2]",
            ),
            (
                stress(&[1.0; 4], Some(&[0.5, 1.5, 1.0, 1.0]), 1.0),
                "volume_fractions[1]",
            ),
        ];
        for (result, want) in cases {
            match result {
                Err(VelocityGradientError::Invalid { field, .. }) => assert_eq!(field, want),
                other => panic!("expected Invalid {want}, got {other:?}"),
            }
        }
    }

    #[test]
    fn kinetic_stress_vanishes_for_an_affine_field() {
        // Residuals are round-off, ~1e-15 of |v| ≈ 3 m/s, so the stress is ~1e-30 of the
        // scale m|v|²/V; 1e-20 of that scale is a loose bound.
        let mut rng = Rng::new(6);
        let x: Vec<[f64; 3]> = (0..40).map(|_| in_ball(&mut rng, C, RM)).collect();
        let v: Vec<[f64; 3]> = x.iter().map(|&p| affine(p)).collect();
        let m: Vec<f64> = (0..40).map(|_| 0.01 + 0.02 * rng.uniform()).collect();
        let f = fit(&x, &v, None);
        let vol = 4.0 / 3.0 * std::f64::consts::PI * RM.powi(3);
        let s = fluctuation_kinetic_stress(&x, &v, &m, None, &f, vol).expect("valid");
        let scale = m.iter().sum::<f64>() * 9.0 / vol;
        assert!(s.iter().flatten().all(|x| x.abs() < 1e-20 * scale), "{s:?}");
    }

    #[test]
    fn kinetic_stress_equals_known_fluctuation_stress() {
        // Fluctuations u built orthogonal to the affine basis: particles come in
        // quadruples c ± a (with +u) and c ± b (with −u), so Σu = 0 and Σ u (x − c)ᵀ = 0.
        // The fit then returns the affine field exactly and the stress must equal
        // (1/V) Σ f m u ⊗ u, to round-off (1e-12 relative).
        let mut rng = Rng::new(7);
        let (mut x, mut v, mut u) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..15 {
            let uk: [f64; 3] = std::array::from_fn(|_| 0.1 * rng.normal());
            let (a, b) = (
                in_ball(&mut rng, [0.0; 3], RM),
                in_ball(&mut rng, [0.0; 3], RM),
            );
            for (d, sign) in [
                (a, 1.0),
                (a.map(|q| -q), 1.0),
                (b, -1.0),
                (b.map(|q| -q), -1.0),
            ] {
                let p: [f64; 3] = std::array::from_fn(|k| C[k] + d[k]);
                let up = uk.map(|q| sign * q);
                x.push(p);
                u.push(up);
                v.push(std::array::from_fn(|k| affine(p)[k] + up[k]));
            }
        }
        let n = x.len();
        let m: Vec<f64> = (0..n).map(|_| 0.01 + 0.02 * rng.uniform()).collect();
        let frac: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
        let f = fit(&x, &v, None);
        assert!(max_abs_diff(&f.grad, &L) < 1e-10 * 25.0);
        let vol = 4.0 / 3.0 * std::f64::consts::PI * RM.powi(3);
        for fractions in [None, Some(&frac[..])] {
            let got = fluctuation_kinetic_stress(&x, &v, &m, fractions, &f, vol).expect("valid");
            let want: [[f64; 3]; 3] = std::array::from_fn(|i| {
                std::array::from_fn(|j| {
                    (0..n)
                        .map(|p| fractions.map_or(1.0, |fr| fr[p]) * m[p] * u[p][i] * u[p][j])
                        .sum::<f64>()
                        / vol
                })
            });
            let scale = want.iter().flatten().fold(0.0_f64, |a, b| a.max(b.abs()));
            assert!(
                max_abs_diff(&got, &want) < 1e-12 * scale,
                "{got:?} vs {want:?}"
            );
            assert!((0..3).all(|i| got[i][i] > 0.0 && got[i][(i + 1) % 3] == got[(i + 1) % 3][i]));
        }
    }
}
