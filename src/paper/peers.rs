//! The LAMMPS cross-check of the loose state, drawn beside bagnold's points: the same
//! 912-particle cell at σn = 25 kPa and V = 118 m/s (Table 3 A's V), steady values over
//! strain 250–400, from `benches/peers/loose-state/REPORT.md` ("Steady values over strain
//! 250–400": the mean of 6 block means of 25 strain ± their standard error; the sphere's
//! e and γ̇, the lid's σn).

/// A LAMMPS run: (what, lid σn Pa, γ̇ 1/s, its standard error, e in the sphere, d m).
pub type PeerPoint = (&'static str, f64, f64, f64, f64, f64);

/// L1 (the peers' cell: monodisperse platforms, force-driven lid) and L2 (bagnold-like
/// platforms and lid).
pub const LAMMPS_25K: [PeerPoint; 2] = [
    ("LAMMPS L1 (peer cell)", 25018.0, 81.0, 0.7, 1.111, 0.04),
    ("LAMMPS L2 (bagnold-like)", 25010.0, 90.6, 1.2, 1.150, 0.04),
];
