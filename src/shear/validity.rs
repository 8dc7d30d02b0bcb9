//! Whether a run's averages are a measurement at all: the summary's `validity` section.
//!
//! A run can end without error and still average nothing worth reporting: a sphere that
//! holds a handful of particles (dilute flight at very high V), a cell whose particles
//! barely touch, a window that fails the trend test (still compacting near jamming), a
//! window too short for its batch means, a lid that never held the target stress, a time
//! step beyond the integrator's stable limit that happened not to blow up, or a window in
//! which no work went in (its energy closure relative to that work is then 0/0: reported
//! as `null` with the reason, not as the 4e300 a division by the smallest float gave). Every threshold is stated here, once, with its reason; each failed check
//! adds one sentence to `warnings`, and `meaningful` is true only when there is none.

use serde::{Deserialize, Serialize};

/// Fewest particles touching the sphere, on average over the window. The seed cell's
/// sphere holds ~300 (measured: 317 on average at 75 kPa over 400 strain, e = 1.19); below 20 a sample's stress is
/// that of a few particles' contacts and flights, and its void ratio moves in steps of
/// one particle's volume (≥ 5 % of the sphere's solid).
pub const MIN_SPHERE_PARTICLES: f64 = 20.0;

/// Fewest touching contacts per free particle, averaged over the window's samples (the
/// coordination number over 2). The seed cell's collisional state at 75 kPa, V = 204 m/s,
/// the paper's most collisional, keeps 0.20 (`tests/stability.rs`); the dilute flight
/// there (88 free particles, e ≈ 14) 0.016 (1.45 contacts in the whole cell on average):
/// the sphere's contact stress is then a collision or two per sample, and the flow a
/// dilute gas between two platforms rather than the sheared granular layer the paper
/// measures. 0.05 lies between the two, a factor 3–4 from each. (Until 2026-12-22: 0.01
/// against the count at the last step alone, a snapshot that one collision more or less
/// decided in the dilute cell.)
pub const MIN_CONTACTS_PER_PARTICLE: f64 = 0.05;

/// Largest relative standard error (batch means) of γ̇, e and σn in the sphere. The
/// stopping rule asks 1 % and 0.5 %; beyond 10 % the mean is not a number to compare
/// with anything (the paper's differences between states are 2–10 %).
pub const MAX_REL_STDERR: f64 = 0.1;

/// Fewest samples per batch of the batch means: with one sample per batch the batch
/// means are the samples themselves, whose correlation the standard error then ignores.
pub const MIN_SAMPLES_PER_BATCH: usize = 2;

/// Largest deviation of the window's time-averaged lid stress from the target, relative.
/// The servo holds it to 1 % over every steady window of the paper's plan (table2-*,
/// table3-* and the 75 kPa point: docs/validation.md) and over 8 strain of a dense state
/// (`tests/servo.rs`); beyond 1 % the lid did not hold σn (a speed limit
/// `drive.servo_max_speed_ratio` too low for the gap to follow the flow, a
/// `drive.servo_relaxation_strain` too long for the window, or a window too short for the
/// lid's boundary term, which falls like 1/T), and the state is not the one at the target
/// to the accuracy the paper's rows are compared at.
pub const MAX_LID_STRESS_DEVIATION: f64 = 0.01;

/// Smallest |work in| over the window, relative to the energies it is compared with
/// (|E| at both ends plus what was dissipated): below 1e-9 the work is round-off of those
/// sums (f64 carries 16 digits; the ledger's sums over a window lose ~6 of them), and the
/// closure relative to it is undefined.
pub const MIN_WORK_REL: f64 = 1e-9;

/// The summary's verdict on its own averages (`summary.json` → `"validity"`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Validity {
    /// True when no check below failed: the averages are a measurement of a steady state.
    pub meaningful: bool,
    /// One sentence per failed check: what, the value, the threshold.
    pub warnings: Vec<String>,
}

/// What the checks read, gathered by the run's summary.
#[derive(Clone, Copy, Debug)]
pub struct Evidence {
    /// The window passed the trend test.
    pub steady: bool,
    /// Samples in the window, and the batches of the batch means.
    pub samples: usize,
    pub batches: usize,
    /// Mean particles touching the sphere over the window.
    pub sphere_particles: f64,
    /// Touching contacts in the cell, the mean over the window's samples, and the free
    /// particles.
    pub contacts: f64,
    pub free_particles: usize,
    /// (mean, standard error) of γ̇, e and σn in the sphere.
    pub shear_rate: (f64, f64),
    pub void_ratio: (f64, f64),
    pub sigma_n: (f64, f64),
    /// Time-averaged lid stress over the window and its target (Pa).
    pub lid_stress_time_avg_pa: f64,
    pub target_pa: f64,
    /// The closure is defined (enough work in the window; [`closure_rel`]).
    pub closure_defined: bool,
    /// The time step and the largest stable one for the drive's contacts (s;
    /// [`crate::scene::shear_cell::ShearCell::stable_dt_s`]).
    pub dt_s: f64,
    pub stable_dt_s: f64,
}

/// The energy residual over the work in, or `None` when the work is below [`MIN_WORK_REL`]
/// of the energies (or not finite).
pub fn closure_rel(residual: f64, work: f64, energy_scale: f64) -> Option<f64> {
    let defined = work.is_finite()
        && residual.is_finite()
        && work != 0.0
        && work.abs() > MIN_WORK_REL * energy_scale.abs();
    defined.then(|| residual / work.abs())
}

/// Check the evidence against every threshold above.
pub fn assess(ev: &Evidence) -> Validity {
    let mut w = Vec::new();
    if !ev.steady {
        w.push(
            "the window failed the trend test (halves disagree or drift beyond 3 standard \
             errors in γ̇, e or the lid stress): the state is still changing"
                .to_string(),
        );
    }
    if ev.samples < MIN_SAMPLES_PER_BATCH * ev.batches {
        w.push(format!(
            "{} samples in the window, fewer than {MIN_SAMPLES_PER_BATCH} per batch of {} \
             batches: the standard errors are not defined",
            ev.samples, ev.batches
        ));
    }
    // A NaN fails each check: written so that only a finite value within bounds passes.
    if ev.sphere_particles.is_nan() || ev.sphere_particles < MIN_SPHERE_PARTICLES {
        w.push(format!(
            "{:.1} particles in the measurement sphere on average, fewer than \
             {MIN_SPHERE_PARTICLES}: its averages are those of a few particles",
            ev.sphere_particles
        ));
    }
    let per_particle = ev.contacts / ev.free_particles.max(1) as f64;
    if per_particle.is_nan() || per_particle < MIN_CONTACTS_PER_PARTICLE {
        w.push(format!(
            "{:.2} contacts among {} free particles on average over the window \
             ({per_particle:.4} per particle, fewer than {MIN_CONTACTS_PER_PARTICLE}): dilute \
             flight, the contact stress is a handful of collisions",
            ev.contacts, ev.free_particles
        ));
    }
    for (name, (mean, err)) in [
        ("γ̇", ev.shear_rate),
        ("e", ev.void_ratio),
        ("σn", ev.sigma_n),
    ] {
        let rel = (err / mean).abs();
        if rel.is_nan() || rel > MAX_REL_STDERR {
            w.push(format!(
                "the relative standard error of {name} is {rel:.3} (mean {mean:.4e} ± \
                 {err:.3e}), more than {MAX_REL_STDERR}"
            ));
        }
    }
    let dev = (ev.lid_stress_time_avg_pa / ev.target_pa - 1.0).abs();
    if dev.is_nan() || dev > MAX_LID_STRESS_DEVIATION {
        w.push(format!(
            "the lid's time-averaged stress {:.1} Pa is {:.1} % off the target {:.1} Pa \
             (more than {} %): the servo did not hold σn over the window (too short, \
             drive.servo_max_speed_ratio too low for the gap to follow, \
             drive.servo_relaxation_strain too long, or a lid whose momentum relaxes slowly: \
             drive.servo_inertia_strain = 1 lightens the law's mass)",
            ev.lid_stress_time_avg_pa,
            100.0 * dev,
            ev.target_pa,
            100.0 * MAX_LID_STRESS_DEVIATION
        ));
    }
    if ev.dt_s > ev.stable_dt_s {
        w.push(format!(
            "the time step dt = {:.3e} s is {:.2}× the stable limit {:.3e} s of velocity \
             Verlet for contacts at the drive's speed: the run survived, but its numbers are \
             those of an integrator beyond its limit (raise time.steps_per_contact)",
            ev.dt_s,
            ev.dt_s / ev.stable_dt_s,
            ev.stable_dt_s
        ));
    }
    if !ev.closure_defined {
        w.push(format!(
            "no work went in over the window (below {MIN_WORK_REL:e} of the energies): \
             energy_closure_rel is undefined (null)"
        ));
    }
    Validity {
        meaningful: w.is_empty(),
        warnings: w,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn good() -> Evidence {
        Evidence {
            steady: true,
            samples: 100,
            batches: 10,
            sphere_particles: 300.0,
            contacts: 200.0,
            free_particles: 750,
            shear_rate: (100.0, 1.0),
            void_ratio: (1.0, 0.005),
            sigma_n: (25_000.0, 250.0),
            lid_stress_time_avg_pa: 25_100.0,
            target_pa: 25_000.0,
            closure_defined: true,
            dt_s: 1e-6,
            stable_dt_s: 2e-6,
        }
    }

    #[test]
    fn a_good_window_is_meaningful_and_each_failure_is_named() {
        assert_eq!(assess(&good()).warnings, Vec::<String>::new());
        assert!(assess(&good()).meaningful);
        let cases: [(Evidence, &str); 9] = [
            (
                Evidence {
                    steady: false,
                    ..good()
                },
                "trend test",
            ),
            (
                Evidence {
                    samples: 19,
                    ..good()
                },
                "19 samples",
            ),
            (
                Evidence {
                    sphere_particles: 7.5,
                    ..good()
                },
                "7.5 particles",
            ),
            (
                Evidence {
                    contacts: 3.0,
                    ..good()
                },
                "3.00 contacts",
            ),
            (
                Evidence {
                    void_ratio: (1.0, f64::NAN),
                    ..good()
                },
                "of e is NaN",
            ),
            (
                Evidence {
                    lid_stress_time_avg_pa: 20_000.0,
                    ..good()
                },
                "20.0 % off",
            ),
            (
                // Just past the 1 % the servo holds over the plan's windows.
                Evidence {
                    lid_stress_time_avg_pa: 25_375.0,
                    ..good()
                },
                "1.5 % off",
            ),
            (
                Evidence {
                    closure_defined: false,
                    ..good()
                },
                "null",
            ),
            (
                Evidence {
                    dt_s: 3e-6,
                    ..good()
                },
                "1.50× the stable limit",
            ),
        ];
        for (ev, says) in cases {
            let v = assess(&ev);
            assert!(!v.meaningful);
            assert_eq!(v.warnings.len(), 1, "{:?}", v.warnings);
            assert!(
                v.warnings[0].contains(says),
                "{:?} lacks {says}",
                v.warnings
            );
        }
    }

    #[test]
    fn closure_is_undefined_without_work() {
        assert_eq!(closure_rel(1e-7, 0.0, 1.0), None);
        assert_eq!(closure_rel(1e-7, 1e-12, 1.0), None);
        assert_eq!(closure_rel(1e-3, 1.0, 10.0), Some(1e-3));
        assert_eq!(closure_rel(f64::NAN, 1.0, 10.0), None);
    }
}
