//! Steady-state statistics of a correlated time series: the mean and its standard
//! error by batch means and by blocking, and a test that the start-up transient has
//! died out.
//!
//! The seed paper measures only "after the flow reached steady state condition"
//! (paper §2); these functions make that a stated, testable rule.
//!
//! Sources:
//! - Batch means: A. M. Law & W. D. Kelton, *Simulation Modeling and Analysis*
//!   (McGraw-Hill), the method of batch means for steady-state output analysis.
//! - Blocking (repeated pair averaging, the standard error rising to a plateau once
//!   blocks outgrow the correlation time): H. Flyvbjerg & H. G. Petersen, "Error
//!   estimates on averages of correlated data", J. Chem. Phys. 91 (1989) 461.
//! - Choosing the plateau automatically, the smallest block length B with
//!   B³ > 2 N (s_B / s_1)⁴: U. Wolff, Comput. Phys. Commun. 156 (2004) 143, Eq. 47;
//!   R. M. Lee et al., Phys. Rev. E 83 (2011) 066706, Eq. 14.
//!
//! Samples are unitless here: the caller's units carry through to mean and stderr.
//! Where the series length is not a multiple of the batch length, the *earliest*
//! samples are dropped, since they are the ones most likely to hold the transient.

/// A mean and its standard error from `n_batches` batches of `batch_len` samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanStderr {
    /// Mean of the samples used (the last `n_batches * batch_len`).
    pub mean: f64,
    /// Standard error of `mean`.
    pub stderr: f64,
    pub n_batches: usize,
    pub batch_len: usize,
}

/// Mean and unbiased variance of `values` (needs ≥ 2 entries).
fn mean_and_variance(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, variance)
}

/// Means of `n_batches` consecutive batches covering the end of `samples`.
fn batch_averages(samples: &[f64], n_batches: usize) -> Option<(Vec<f64>, usize)> {
    let batch_len = samples.len().checked_div(n_batches)?;
    if n_batches < 2 || batch_len == 0 || samples.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let used = &samples[samples.len() - n_batches * batch_len..];
    let means = used
        .chunks_exact(batch_len)
        .map(|b| b.iter().sum::<f64>() / batch_len as f64)
        .collect();
    Some((means, batch_len))
}

/// Batch-means estimate (Law & Kelton): split the series into `n_batches` equal
/// consecutive batches; if each batch is much longer than the correlation time the
/// batch means are nearly independent and `stderr = sd(batch means) / √n_batches`.
///
/// `None` if `n_batches < 2`, there are fewer samples than batches, or a sample is not
/// finite.
pub fn batch_means(samples: &[f64], n_batches: usize) -> Option<MeanStderr> {
    let (means, batch_len) = batch_averages(samples, n_batches)?;
    let (mean, variance) = mean_and_variance(&means);
    Some(MeanStderr {
        mean,
        stderr: (variance / n_batches as f64).sqrt(),
        n_batches,
        batch_len,
    })
}

/// One level of the Flyvbjerg–Petersen blocking transformation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockingLevel {
    /// Samples per block, 2^level.
    pub block_len: usize,
    pub n_blocks: usize,
    /// Standard error of the mean estimated from blocks of this length; it rises with
    /// `block_len` until blocks outgrow the correlation time, then plateaus.
    pub stderr: f64,
    /// Standard error of `stderr` itself, `stderr / √(2 (n_blocks − 1))`
    /// (Flyvbjerg & Petersen 1989).
    pub stderr_uncertainty: f64,
}

/// The blocking table: level 0 is the raw series, each next level averages
/// neighbouring pairs (dropping the earliest element when the count is odd), down to
/// 2 blocks. Empty if there are fewer than 2 samples or a sample is not finite.
pub fn blocking_levels(samples: &[f64]) -> Vec<BlockingLevel> {
    if samples.iter().any(|x| !x.is_finite()) {
        return Vec::new();
    }
    let mut levels = Vec::new();
    let mut blocks = samples.to_vec();
    let mut block_len = 1;
    while blocks.len() >= 2 {
        let n_blocks = blocks.len();
        let (_, variance) = mean_and_variance(&blocks);
        let stderr = (variance / n_blocks as f64).sqrt();
        levels.push(BlockingLevel {
            block_len,
            n_blocks,
            stderr,
            stderr_uncertainty: stderr / (2.0 * (n_blocks as f64 - 1.0)).sqrt(),
        });
        let tail = &blocks[n_blocks % 2..];
        blocks = tail.chunks_exact(2).map(|p| 0.5 * (p[0] + p[1])).collect();
        block_len *= 2;
    }
    levels
}

/// Fewest blocks [`blocking_mean_stderr`] accepts at its chosen level; with 8 blocks
/// the standard error is itself uncertain by 1/√14 ≈ 27%.
pub const MIN_BLOCKS: usize = 8;

/// Mean and standard error by blocking, the plateau level chosen automatically.
///
/// Rule: the smallest block length B = 2^l with B³ > 2 N (s_B / s_1)⁴, where N is the
/// series length and s_B the level's standard error (Wolff 2004 Eq. 47, Lee et al. 2011
/// Eq. 14). (s_B / s_1)² estimates the statistical inefficiency n_corr, and the rule
/// balances the bias of too-short blocks (which underestimate s) against the scatter
/// of too few blocks. The mean is that of the samples the chosen level keeps.
///
/// `None` when no level satisfies the rule with at least [`MIN_BLOCKS`] blocks: the
/// series is too short for its correlation time, so collect more samples.
pub fn blocking_mean_stderr(samples: &[f64]) -> Option<MeanStderr> {
    let levels = blocking_levels(samples);
    let s1 = levels.first()?.stderr;
    let n = samples.len() as f64;
    let chosen = levels.iter().find(|l| {
        // A constant series (s1 = 0) is already on its plateau of zero.
        let ratio = if s1 > 0.0 { l.stderr / s1 } else { 1.0 };
        (l.block_len as f64).powi(3) > 2.0 * n * ratio.powi(4)
    })?;
    if chosen.n_blocks < MIN_BLOCKS {
        return None;
    }
    let used = &samples[samples.len() - chosen.n_blocks * chosen.block_len..];
    Some(MeanStderr {
        mean: used.iter().sum::<f64>() / used.len() as f64,
        stderr: chosen.stderr,
        n_batches: chosen.n_blocks,
        batch_len: chosen.block_len,
    })
}

/// Settings of the steady-state test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyStateCriteria {
    /// Batches the window is cut into; even and ≥ 4. Each batch must be much longer
    /// than the correlation time, or the test turns strict (says "not steady" more often).
    pub n_batches: usize,
    /// How many combined standard errors a difference may reach and still pass.
    pub k_sigma: f64,
}

impl Default for SteadyStateCriteria {
    /// 20 batches, 3σ: for a stationary series each of the two checks then fails by
    /// chance about 1% of the time (Student t with ~18 degrees of freedom).
    fn default() -> Self {
        Self {
            n_batches: 20,
            k_sigma: 3.0,
        }
    }
}

/// The numbers behind [`transient_ended`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyStateTest {
    /// Mean of the second half of the window minus that of the first half.
    pub half_difference: f64,
    /// Combined standard error of that difference.
    pub half_difference_stderr: f64,
    /// Least-squares drift over the whole window (slope × window length), in the
    /// samples' units.
    pub drift: f64,
    /// Standard error of `drift`.
    pub drift_stderr: f64,
    /// Both checks passed.
    pub steady: bool,
}

/// Steady-state test of a candidate window, on its batch means (Law & Kelton):
///
/// 1. *Halves:* the means of the first and second halves of the batches differ by at
///    most `k_sigma` combined standard errors, `√(s₁² + s₂²)`, each half's error from
///    the scatter of its own batch means.
/// 2. *Trend:* the least-squares slope of the batch means against time, times the
///    window length, is at most `k_sigma` of its standard errors (from the regression
///    residuals, n − 2 degrees of freedom).
///
/// `None` if `n_batches` is odd or < 4, `k_sigma` is not finite and > 0, there are fewer
/// samples than batches, or a sample is not finite.
pub fn steady_state_test(
    samples: &[f64],
    criteria: &SteadyStateCriteria,
) -> Option<SteadyStateTest> {
    let (k, k_sigma) = (criteria.n_batches, criteria.k_sigma);
    if k < 4 || k % 2 != 0 || !(k_sigma.is_finite() && k_sigma > 0.0) {
        return None;
    }
    let (means, _) = batch_averages(samples, k)?;
    let (m1, v1) = mean_and_variance(&means[..k / 2]);
    let (m2, v2) = mean_and_variance(&means[k / 2..]);
    let half = (k / 2) as f64;
    let half_difference = m2 - m1;
    let half_difference_stderr = ((v1 + v2) / half).sqrt();

    // Ordinary least squares of batch mean on batch index j = 0..k−1.
    let (j_mean, y_mean) = ((k as f64 - 1.0) / 2.0, means.iter().sum::<f64>() / k as f64);
    let sxx: f64 = (0..k).map(|j| (j as f64 - j_mean).powi(2)).sum();
    let sxy: f64 = (0..k)
        .map(|j| (j as f64 - j_mean) * (means[j] - y_mean))
        .sum();
    let slope_per_batch = sxy / sxx;
    let residual_ss: f64 = (0..k)
        .map(|j| (means[j] - y_mean - slope_per_batch * (j as f64 - j_mean)).powi(2))
        .sum();
    let slope_stderr = (residual_ss / (k as f64 - 2.0) / sxx).sqrt();
    let (drift, drift_stderr) = (slope_per_batch * k as f64, slope_stderr * k as f64);

    let steady = half_difference.abs() <= k_sigma * half_difference_stderr
        && drift.abs() <= k_sigma * drift_stderr;
    Some(SteadyStateTest {
        half_difference,
        half_difference_stderr,
        drift,
        drift_stderr,
        steady,
    })
}

/// Whether the start-up transient has died out over `samples`, the candidate steady
/// window: both checks of [`steady_state_test`] pass. `false` when the test cannot be
/// run (too few samples, bad criteria, non-finite samples): steadiness is not assumed.
pub fn transient_ended(samples: &[f64], criteria: &SteadyStateCriteria) -> bool {
    steady_state_test(samples, criteria).is_some_and(|t| t.steady)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::engine::rng::Rng;

    /// Stationary AR(1): x₀ ~ N(0, σ²), x_t = ρ x_{t−1} + σ √(1 − ρ²) ε_t, so every
    /// x_t ~ N(0, σ²) and corr(x_t, x_{t+k}) = ρ^k.
    fn ar1(rng: &mut Rng, n: usize, rho: f64, sigma: f64) -> Vec<f64> {
        let mut x = sigma * rng.normal();
        let kick = sigma * (1.0 - rho * rho).sqrt();
        (0..n)
            .map(|_| {
                let now = x;
                x = rho * x + kick * rng.normal();
                now
            })
            .collect()
    }

    /// Standard error of the mean of N samples of AR(1), large-N limit:
    /// σ/√N · √((1 + ρ)/(1 − ρ)). The finite-N correction to the variance is
    /// 2ρ/(N (1 − ρ)² g) with g = (1 + ρ)/(1 − ρ), < 0.02% for the cases below.
    fn ar1_stderr(n: usize, rho: f64, sigma: f64) -> f64 {
        sigma / (n as f64).sqrt() * ((1.0 + rho) / (1.0 - rho)).sqrt()
    }

    /// Over `replicas` AR(1) series: the RMS of the batch-means (32 batches) and of
    /// the blocking stderr estimates, and the SD of the replica means.
    fn replica_stderrs(seed: u64, rho: f64, replicas: usize) -> (f64, f64, f64) {
        let (n, sigma) = (1 << 15, 2.0);
        let mut rng = Rng::new(seed);
        let (mut batch_ss, mut block_ss, mut means) = (0.0, 0.0, Vec::new());
        for _ in 0..replicas {
            let x = ar1(&mut rng, n, rho, sigma);
            let b = batch_means(&x, 32).expect("32 batches of 1024");
            let auto = blocking_mean_stderr(&x).expect("long enough to block");
            batch_ss += b.stderr * b.stderr;
            block_ss += auto.stderr * auto.stderr;
            means.push(b.mean);
        }
        let r = replicas as f64;
        let spread = (means.iter().map(|m| m * m).sum::<f64>() / r).sqrt(); // true mean is 0
        let want = ar1_stderr(n, rho, sigma);
        (
            (batch_ss / r).sqrt() / want,
            (block_ss / r).sqrt() / want,
            spread / want,
        )
    }

    #[test]
    fn ar1_stderr_matches_the_analytic_value() {
        // N = 2^15, ρ = 0.8 (g = 9), 200 replicas. Tolerances on the RMS estimate:
        // - batch means, 32 batches: each variance estimate scatters by √(2/31) = 25%,
        //   so the replica average of 200 by 1.8% (0.9% on the stderr); the bias from
        //   batch-to-batch correlation is 2ρ/((1 − ρ)² b g) = 0.4% for b = 1024.
        //   Bound 4% on the stderr ≈ 4σ + bias.
        // - blocking: the rule picks B = 256 (128 blocks): scatter 12.5% per replica,
        //   0.9% on the average (0.45% on the stderr), bias 1.7% in variance. Bound 4%.
        // - spread of replica means: sample SD of 200 normal means, ±5% per σ;
        //   bound 20% = 4σ (it checks the generator, not the estimators).
        let (batch, block, spread) = replica_stderrs(11, 0.8, 200);
        assert!(
            (batch - 1.0).abs() < 0.04,
            "batch means / analytic = {batch}"
        );
        assert!((block - 1.0).abs() < 0.04, "blocking / analytic = {block}");
        assert!(
            (spread - 1.0).abs() < 0.20,
            "replica spread / analytic = {spread}"
        );
    }

    #[test]
    fn white_noise_stderr_is_sigma_over_root_n() {
        // ρ = 0: the same tolerances apply, with no correlation bias at all.
        let (batch, block, spread) = replica_stderrs(12, 0.0, 200);
        assert!(
            (batch - 1.0).abs() < 0.04,
            "batch means / analytic = {batch}"
        );
        assert!((block - 1.0).abs() < 0.04, "blocking / analytic = {block}");
        assert!(
            (spread - 1.0).abs() < 0.20,
            "replica spread / analytic = {spread}"
        );
        // A single series: naive σ/√N is right for white noise, within its 4σ of 1.6%.
        let x = ar1(&mut Rng::new(13), 1 << 15, 0.0, 1.0);
        let naive = blocking_levels(&x)[0].stderr;
        assert!((naive * (x.len() as f64).sqrt() - 1.0).abs() < 0.016);
    }

    #[test]
    fn blocking_rule_picks_longer_blocks_for_stronger_correlation() {
        // B³ > 2N g²: for N = 2^15, white noise needs B > 40 (64), g = 9 needs B > 175
        // (256), g = 19 (ρ = 0.9) needs B > 290 (512). Estimated g scatters, so allow
        // one level either side.
        for (rho, expected) in [(0.0, 64), (0.8, 256), (0.9, 512)] {
            let x = ar1(&mut Rng::new(14), 1 << 15, rho, 1.0);
            let b = blocking_mean_stderr(&x).expect("long enough").batch_len;
            assert!(
                [expected / 2, expected, expected * 2].contains(&b),
                "ρ {rho}: B {b}"
            );
        }
        // Far too short for ρ = 0.999 (g ≈ 2000): no level passes with 8 blocks.
        assert_eq!(
            blocking_mean_stderr(&ar1(&mut Rng::new(15), 4096, 0.999, 1.0)),
            None
        );
    }

    #[test]
    fn blocking_levels_agree_with_batch_means() {
        // For N = 2^k, level l is batch means with N / 2^l batches: same numbers up to
        // the round-off of repeated pair averaging (1e-12 relative).
        let x = ar1(&mut Rng::new(16), 1 << 12, 0.5, 1.0);
        let levels = blocking_levels(&x);
        assert_eq!(levels.len(), 12);
        for l in &levels {
            let b = batch_means(&x, l.n_blocks).expect("valid");
            assert_eq!((b.batch_len, b.n_batches), (l.block_len, l.n_blocks));
            assert!((b.stderr - l.stderr).abs() < 1e-12 * l.stderr);
        }
        // Odd lengths drop the earliest sample at each level.
        let odd = blocking_levels(&x[..1001]);
        assert_eq!(
            odd.iter().map(|l| l.n_blocks).collect::<Vec<_>>(),
            [1001, 500, 250, 125, 62, 31, 15, 7, 3]
        );
    }

    #[test]
    fn batch_means_edge_cases() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
        // 7 samples in 3 batches of 2: the earliest sample is dropped.
        let b = batch_means(&x, 3).expect("valid");
        assert_eq!((b.mean, b.batch_len), (4.5, 2));
        assert!((b.stderr - (4.0_f64 / 3.0).sqrt()).abs() < 1e-15); // means 2.5, 4.5, 6.5
        assert_eq!(batch_means(&x, 1), None);
        assert_eq!(batch_means(&x, 0), None);
        assert_eq!(batch_means(&x, 8), None);
        assert_eq!(batch_means(&[1.0, f64::NAN, 3.0, 4.0], 2), None);
        let flat = batch_means(&[2.0; 10], 5).expect("valid");
        assert_eq!((flat.mean, flat.stderr), (2.0, 0.0));
        let flat_auto = blocking_mean_stderr(&[2.0; 4096]).expect("constant is steady");
        assert_eq!((flat_auto.mean, flat_auto.stderr), (2.0, 0.0));
        assert!(blocking_levels(&[1.0]).is_empty() && blocking_mean_stderr(&[]).is_none());
    }

    #[test]
    fn stationary_series_pass_the_steady_state_test() {
        // AR(1), ρ = 0.9 (correlation time ~10), 20 batches of 1000 ≫ 10. Each check
        // alone fails by chance with P(|t₁₈| > 3) ≈ 0.8%, so about 1.5% of windows fail
        // one of them; binomial SD over 200 windows ≈ 0.9%. Bound: ≤ 6% (12 windows).
        let criteria = SteadyStateCriteria::default();
        let mut rng = Rng::new(21);
        let failures = (0..200)
            .filter(|_| !transient_ended(&ar1(&mut rng, 20_000, 0.9, 1.0), &criteria))
            .count();
        assert!(
            failures <= 12,
            "{failures} of 200 stationary windows failed"
        );
        let flat = steady_state_test(&[3.0; 100], &criteria).expect("valid");
        assert!(flat.steady && flat.drift == 0.0);
    }

    #[test]
    fn trends_and_transients_are_detected() {
        let criteria = SteadyStateCriteria::default();
        // A noise-free ramp: zero residual scatter, so any slope fails.
        let ramp: Vec<f64> = (0..1000).map(|t| 1e-3 * t as f64).collect();
        let t = steady_state_test(&ramp, &criteria).expect("valid");
        assert!(!t.steady && (t.drift - 1.0).abs() < 1e-9, "{t:?}");
        // AR(1) (σ = 1, ρ = 0.9) plus a drift of 1.0 over 20 000 samples: the drift's
        // standard error is ≈ 0.11, so a 3σ test misses it with negligible probability.
        // Require ≥ 98% of 200 windows flagged.
        let mut rng = Rng::new(22);
        let flagged = (0..200)
            .filter(|_| {
                let x = ar1(&mut rng, 20_000, 0.9, 1.0);
                let trended: Vec<f64> = x
                    .iter()
                    .enumerate()
                    .map(|(i, v)| v + i as f64 / 20_000.0)
                    .collect();
                !transient_ended(&trended, &criteria)
            })
            .count();
        assert!(flagged >= 196, "only {flagged} of 200 trends flagged");
        // A start-up relaxation A e^{−t/τ} with τ = 2000 samples on top of the noise:
        // a window from t = 0 still holds it; one starting at 15τ (e^{−15} ≈ 3e-7 of
        // A = 5) does not.
        let x = ar1(&mut Rng::new(23), 50_000, 0.9, 1.0);
        let relaxing: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, v)| v + 5.0 * (-(i as f64) / 2000.0).exp())
            .collect();
        assert!(!transient_ended(&relaxing[..20_000], &criteria));
        assert!(transient_ended(&relaxing[30_000..], &criteria));
    }

    #[test]
    fn steady_state_test_refuses_bad_settings() {
        let x = vec![0.0; 100];
        for (n_batches, k_sigma) in [
            (3, 3.0),
            (2, 3.0),
            (7, 3.0),
            (10, 0.0),
            (10, f64::NAN),
            (200, 3.0),
        ] {
            let c = SteadyStateCriteria { n_batches, k_sigma };
            assert_eq!(steady_state_test(&x, &c), None, "{c:?}");
            assert!(!transient_ended(&x, &c));
        }
    }
}
