//! The paper's central claim (its Tables 2 and 3): at one σn and void ratio, γ̇d is the
//! same for d = 1 mm, 1 cm and 4 cm.
//!
//! Why it must hold: with σn, ρp and E fixed, the Hertz–Mindlin dynamics are exactly
//! self-similar in d (forces ∝ E d², dashpot forces ∝ d², times ∝ d) and every rule of the
//! scene — cell, packing, skin, time step, servo, sampling — is in units of d or of
//! strain. So with one seed the three runs are the same run up to round-off; the flow's
//! chaos then amplifies round-off into statistically independent realisations of one
//! steady state.
//!
//! Contract:
//! 1. *Exact similarity*: for the first 0.5 of strain, before chaos has amplified
//!    round-off (measured: bitwise-equal samples at strain 0.25, 1e-6 at 0.5, 1e-3 at
//!    0.75), e, γ̇d and the gap in units of d agree within 1e-5 across the three sizes. A
//!    failure means some rule of the engine is not scale-free.
//!
//! Exact similarity implies the collapse of every steady average, which is why the test
//! is on the dynamics and not on the averages: the 1 % on steady values is not
//! testable at CI cost. Measured over strain 4–12 of this state (V = 2.6 m/s,
//! e ≈ 0.83, Table 2 rows E–G): γ̇d = 0.2360 ± 0.0029 m/s at 4 cm and 0.2145 ± 0.0062 at
//! 1 cm, e = 0.8245 ± 0.0032 and 0.8097 ± 0.0056 — a 3σ gap between two realisations of
//! one law, so batch means over 8 strain underestimate the error of this slowly
//! drifting state; resolving 1 % would take hundreds of strain per size.

use bagnold::measure::{sample, SpherePlacement};
use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec};

const SIZES: [f64; 3] = [0.04, 0.01, 0.001];

#[test]
fn runs_are_self_similar_in_d() {
    let mut cells: Vec<ShearCell> = SIZES
        .iter()
        .map(|&d| ShearCell::new(&ShearCellSpec::seed(d, 950.0, 2.6)).unwrap())
        .collect();
    for target in [0.25, 0.5] {
        let mut rows = Vec::new();
        for c in cells.iter_mut() {
            while c.strain() < target {
                c.step().unwrap();
            }
            c.set_record_contacts(true);
            c.step().unwrap();
            c.set_record_contacts(false);
            let s = sample(c, &SpherePlacement::default().resolve(c)).unwrap();
            let d = c.spec().d_m;
            rows.push([s.void_ratio, s.shear_rate_per_s * d, c.height() / d]);
        }
        for r in &rows[1..] {
            for k in 0..3 {
                let rel = (r[k] / rows[0][k] - 1.0).abs();
                assert!(
                    rel < 1e-5,
                    "strain {target}, quantity {k}: {:?} vs {:?}",
                    r,
                    rows[0]
                );
            }
        }
    }
}
