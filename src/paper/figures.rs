//! Analysis behind the paper's Figures 4 and 5: the log–log slope of σn against γ̇ with
//! its confidence interval, and the transform of (σn, γ̇d) into flow thickness and
//! depth-averaged velocity (paper Eq. 4–5).

use crate::error::{Error, Result};

/// Least-squares fit of ln y = a + b ln x.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SlopeFit {
    pub slope: f64,
    pub intercept: f64,
    /// Half width of the 95 % confidence interval of the slope (Student t, n − 2 dof).
    pub slope_ci95: f64,
    pub points: usize,
}

/// Two-sided 95 % Student t quantile for `dof` degrees of freedom (table to 30, then the
/// normal limit with the first-order correction 1.96 + 2.4/dof).
fn t95(dof: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match dof {
        0 => f64::INFINITY,
        d if d <= 30 => T[d - 1],
        d => 1.960 + 2.4 / d as f64,
    }
}

/// Fit the slope of ln y against ln x (all values > 0).
pub fn loglog_slope(x: &[f64], y: &[f64]) -> Result<SlopeFit> {
    if x.len() != y.len() || x.len() < 3 {
        return Err(Error::Config(format!(
            "a log-log slope needs at least 3 paired points, got {} and {}",
            x.len(),
            y.len()
        )));
    }
    if let Some(bad) = x.iter().chain(y).find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(Error::invalid("log-log point", bad, "finite values > 0"));
    }
    let n = x.len() as f64;
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxx: f64 = lx.iter().map(|a| (a - mx).powi(2)).sum();
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let rss: f64 = lx
        .iter()
        .zip(&ly)
        .map(|(a, b)| (b - intercept - slope * a).powi(2))
        .sum();
    let se = (rss / (n - 2.0) / sxx).sqrt();
    Ok(SlopeFit {
        slope,
        intercept,
        slope_ci95: t95(x.len() - 2) * se,
        points: x.len(),
    })
}

/// Depth-averaged solid fraction of a flow whose base has void ratio `e_base`, paper
/// Eq. 5a: υs = 0.75 υs^b with υs^b = 1/(1 + e).
pub fn mean_solid_fraction(e_base: f64) -> f64 {
    0.75 / (1.0 + e_base)
}

/// Flow thickness H (m) whose weight gives basal stress σn, paper Eq. 4:
/// σn = ρp υs g H.
pub fn flow_thickness_m(sigma_n_pa: f64, rho_p: f64, e_base: f64, g: f64) -> f64 {
    sigma_n_pa / (rho_p * mean_solid_fraction(e_base) * g)
}

/// Ū d (m²/s) for a flow of thickness H sheared at γ̇d, paper Eq. 5c: Ū d = γ̇d H/2.
pub fn u_bar_d(gamma_dot_d_m_per_s: f64, thickness_m: f64) -> f64 {
    0.5 * gamma_dot_d_m_per_s * thickness_m
}

/// The thickness of a flow with mean velocity Ū of grains of size d, given the
/// collisional law σn = k (γ̇d)^s fitted to Figure 4 (`fit` on σn against γ̇d): solves
/// Ū d = γ̇d(σn(H)) H / 2 for H, where σn(H) is Eq. 4. Monotone in H, so bisection.
pub fn thickness_for_velocity(
    fit: &SlopeFit,
    u_bar_m_per_s: f64,
    d_m: f64,
    rho_p: f64,
    e_base: f64,
    g: f64,
) -> f64 {
    let target = u_bar_m_per_s * d_m;
    let ud = |h: f64| {
        let sigma = rho_p * mean_solid_fraction(e_base) * g * h;
        // σ = exp(a) (γ̇d)^s  ⇒  γ̇d = (σ / exp(a))^{1/s}.
        let gd = (sigma.ln() - fit.intercept) / fit.slope;
        u_bar_d(gd.exp(), h)
    };
    let (mut lo, mut hi) = (1e-6f64, 1e4f64);
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if ud(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo * hi).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_power_law_has_exact_slope_and_zero_interval() {
        let x = [1.0, 2.0, 4.0, 8.0];
        let y: Vec<f64> = x.iter().map(|v: &f64| 3.0 * v * v).collect();
        let f = loglog_slope(&x, &y).unwrap();
        assert!(
            (f.slope - 2.0).abs() < 1e-12 && f.slope_ci95 < 1e-9,
            "{f:?}"
        );
        assert!((f.intercept - 3.0f64.ln()).abs() < 1e-12);
    }

    #[test]
    fn noisy_slope_interval_covers_the_truth() {
        // y = x² with ±2 % multiplicative wiggle of fixed sign pattern.
        let x = [1.0, 1.7, 2.9, 5.0, 8.5, 14.4, 24.5, 41.7];
        let w = [1.02, 0.98, 1.01, 0.99, 1.02, 0.98, 1.0, 1.01];
        let y: Vec<f64> = x.iter().zip(&w).map(|(a, b)| a * a * b).collect();
        let f = loglog_slope(&x, &y).unwrap();
        assert!((f.slope - 2.0).abs() < f.slope_ci95, "{f:?}");
        assert!(f.slope_ci95 < 0.05);
    }

    /// Hand calculation (paper Eq. 4–5) on two points. With e = 1.175, ρp = 1095 and
    /// g = 9.81: υs = 0.75/2.175 = 0.344828, so σn = 1095·0.344828·9.81·H = 3704.14 H.
    /// Point 1: σn = 24665 Pa, γ̇d = 2.65 m/s (the paper's Table 3 A) ⇒ H = 6.6588 m and
    /// Ūd = 2.65·6.6588/2 = 8.8229 m²/s. Point 2: σn = 950 Pa, γ̇d = 0.5 ⇒ H = 0.25647 m,
    /// Ūd = 0.064117 m²/s.
    #[test]
    fn transform_matches_hand_calculation() {
        let (rho, e, g) = (1095.0, 1.175, 9.81);
        for (sigma, gd, h_hand, ud_hand) in [
            (24665.0, 2.65, 6.6588, 8.8229),
            (950.0, 0.5, 0.25647, 0.064117),
        ] {
            let h = flow_thickness_m(sigma, rho, e, g);
            assert!((h / h_hand - 1.0).abs() < 1e-4, "H {h} vs {h_hand}");
            let ud = u_bar_d(gd, h);
            assert!((ud / ud_hand - 1.0).abs() < 1e-4, "Ūd {ud} vs {ud_hand}");
        }
    }

    /// The paper's worked examples with its own collisional law (slope 2 through Table
    /// 3 A): a 5 cm rock avalanche at 40 m/s and a 1 mm snow avalanche at 40 m/s. By hand:
    /// k = 24665/2.65² = 3512.3, γ̇d = √(3704.14 H/k) = 1.02695 √H, Ūd = 0.51348 H^{3/2},
    /// so H = (Ūd/0.51348)^{2/3}: 2.477 m for Ūd = 2 and 0.1824 m for Ūd = 0.04. The paper
    /// reads "about 3 m" and "only 20 cm" off its Figure 5.
    #[test]
    fn worked_examples() {
        let fit = SlopeFit {
            slope: 2.0,
            intercept: (24665.0f64 / (2.65f64 * 2.65)).ln(),
            slope_ci95: 0.0,
            points: 0,
        };
        let rock = thickness_for_velocity(&fit, 40.0, 0.05, 1095.0, 1.175, 9.81);
        let snow = thickness_for_velocity(&fit, 40.0, 0.001, 1095.0, 1.175, 9.81);
        assert!((rock - 2.477).abs() < 0.005, "{rock}");
        assert!((snow - 0.1824).abs() < 0.0005, "{snow}");
    }
}
