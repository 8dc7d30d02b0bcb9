//! The seed paper's own numbers, each with where in the paper it comes from: the rows of
//! Tables 2 and 3, the void ratios its experiments are run at, and the constants and
//! worked examples of Figure 5. The report sets bagnold's values beside these.

/// Target void ratio of Table 2 rows A–C (its e = 1.181, 1.188, 1.198 at ≈ 950 Pa).
pub const E_LOOSE_T2: f64 = 1.18;
/// Target void ratio of Table 3 (its e = 1.174, 1.177, 1.168 at ≈ 25 kPa), of Figure 4
/// (e ≈ 1.175) and of Figure 3's loosest state; Figure 5's υs (Eq. 5a) is taken at it.
pub const E_LOOSE: f64 = 1.175;
/// Target void ratio of Table 2 rows E–G (its e = 0.823, 0.824, 0.828) and of Figure 3's
/// densest state.
pub const E_DENSE: f64 = 0.826;

/// A row of the paper's Tables 2 and 3: (id, e, σn Pa, d m, γ̇ 1/s, γ̇d m/s).
pub type PaperRow = (&'static str, f64, f64, f64, f64, f64);

/// Table 2 of the paper, σn ≈ 950 Pa (D and H are Savage & Sayed's experiments).
pub const PAPER_TABLE2: [PaperRow; 8] = [
    ("A", 1.181, 937.0, 0.04, 12.47, 0.499),
    ("B", 1.188, 921.0, 0.01, 49.6, 0.496),
    ("C", 1.198, 905.0, 0.001, 494.8, 0.495),
    ("D", 1.169, 966.0, 0.001, 570.0, 0.57),
    ("E", 0.823, 970.0, 0.04, 6.19, 0.248),
    ("F", 0.824, 924.0, 0.01, 24.87, 0.249),
    ("G", 0.828, 900.0, 0.001, 245.0, 0.245),
    ("H", 0.908, 967.0, 0.001, 237.0, 0.237),
];

/// Table 3 of the paper (25 kPa).
pub const PAPER_TABLE3: [PaperRow; 3] = [
    ("A", 1.174, 24665.0, 0.04, 66.29, 2.65),
    ("B", 1.177, 24389.0, 0.01, 263.4, 2.64),
    ("C", 1.168, 24856.0, 0.001, 2649.0, 2.65),
];

/// Material constants of Figure 5 (Eq. 4): the particle density of Table 1 (kg/m³) and
/// Earth's gravity (m/s²).
pub const RHO_P: f64 = 1095.0;
pub const G: f64 = 9.81;

/// The paper's worked examples of Figure 5: (what, d m, Ū m/s, thickness it reads, m).
pub const WORKED: [(&str, f64, f64, f64); 2] = [
    ("5 cm rock avalanche at 40 m/s", 0.05, 40.0, 3.0),
    ("1 mm snow avalanche at 40 m/s", 0.001, 40.0, 0.20),
];

/// Figure 5's reference velocities (m/s): debris 40, snow 50, rock 100.
pub const REFERENCE_U: [f64; 3] = [40.0, 50.0, 100.0];
