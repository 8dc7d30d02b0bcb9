//! Range checks: every value against its allowed range, then the cross-field rules.

use super::error::ProfileError;
use super::Profile;
use std::fmt;

/// Floats as a user would write them: `-5`, `0.04`, `3250000000`, `1e-12`.
pub(super) fn show(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-4..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn check(ok: bool, key: &str, value: impl fmt::Display, allowed: &str) -> Result<(), ProfileError> {
    match ok {
        true => Ok(()),
        false => Err(ProfileError::Invalid {
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }),
    }
}

/// The tallest cell a profile may ask for (in d).
const MAX_HEIGHT_D: f64 = 1e4;
/// The smallest and the largest particle diameter (m).
const MIN_D_M: f64 = 1e-9;
const MAX_D_M: f64 = 1e3;
/// The loosest initial packing.
const MIN_SOLID_FRACTION: f64 = 0.01;
/// The slowest shear or impact speed that sets the time step (m/s): tc at 1e-6 m/s is 16
/// times that at 1 m/s; far below, the step is no longer a time step.
const MIN_SPEED: f64 = 1e-6;

/// The range a float key allows; NaN fails every one.
#[derive(Clone, Copy)]
enum Bound {
    Above(f64),
    AtLeast(f64),
    /// (lo, hi]
    OpenClosed(f64, f64),
    /// (lo, hi)
    Open(f64, f64),
    /// [lo, hi]
    Closed(f64, f64),
}

/// Check `v` against `bound`; `noun` and `unit` (may be empty) word the allowed range.
#[rustfmt::skip]
fn range(key: &str, v: f64, bound: Bound, noun: &str, unit: &str) -> Result<(), ProfileError> {
    let (ok, allowed) = match bound {
        Bound::Above(lo) => (v.is_finite() && v > lo, format!("a finite {noun} > {}", show(lo))),
        Bound::AtLeast(lo) => (v.is_finite() && v >= lo, format!("a finite {noun} >= {}", show(lo))),
        Bound::OpenClosed(lo, hi) => (v > lo && v <= hi, format!("a {noun} in ({}, {}]", show(lo), show(hi))),
        Bound::Open(lo, hi) => (v > lo && v < hi, format!("a {noun} in ({}, {})", show(lo), show(hi))),
        Bound::Closed(lo, hi) => (v >= lo && v <= hi, format!("a {noun} in [{}, {}]", show(lo), show(hi))),
    };
    let allowed = if unit.is_empty() { allowed } else { format!("{allowed} {unit}") };
    check(ok, key, show(v), &allowed)
}

impl Profile {
    /// Check every range, then the cross-field constraints; the first violation is returned.
    pub fn validate(&self) -> Result<(), ProfileError> {
        use Bound::*;
        let (m, p, c) = (&self.material, &self.particles, &self.cell);
        let (d, t, s) = (&self.drive, &self.time, &self.measure);
        #[rustfmt::skip]
        let rows = [
            ("material.young_pa", m.young_pa, Above(0.0), "modulus", "Pa"),
            ("material.poisson", m.poisson, Open(-1.0, 0.5), "ratio", ""),
            ("material.density_kg_m3", m.density_kg_m3, Above(0.0), "density", "kg/m3"),
            ("material.friction", m.friction, AtLeast(0.0), "coefficient", ""),
            ("material.restitution", m.restitution, OpenClosed(0.0, 1.0), "coefficient", ""),
            // Every length in metres is d times a length in d: at d = 5e-324 m the packing's
            // grid index overflowed (a panic), from about 1e-100 m down and 1e100 m up the
            // time step under- or overflowed (tests/malformed_cli.rs). 1 nm to 1 km holds
            // every granular material with room to spare.
            ("particles.d_m", p.d_m, Closed(MIN_D_M, MAX_D_M), "diameter", "m"),
            ("particles.dmin_ratio", p.dmin_ratio, Above(0.0), "ratio", ""),
            ("particles.dmax_ratio", p.dmax_ratio, Above(0.0), "ratio", ""),
            ("cell.lx_d", c.lx_d, Above(0.0), "length", "(in d)"),
            ("cell.ly_d", c.ly_d, Above(0.0), "length", "(in d)"),
            // The packing's and the neighbour search's grids are sized by the height: a
            // cell of 1e7 d took 35 s to build, 1e9 d aborted on a 1 TB allocation
            // (tests/malformed_inputs.rs). 1e4 d is far beyond any plane-shear cell.
            ("cell.height_d", c.height_d, OpenClosed(0.0, MAX_HEIGHT_D), "height", "(in d)"),
            // The start's height grows as 1/φ0 (φ0 = 1e-12 aborted on a 4 PB allocation);
            // at 0.01 the flow already starts 35 times taller than at the default 0.35.
            ("cell.initial_solid_fraction", c.initial_solid_fraction, Closed(MIN_SOLID_FRACTION, 0.38),
                "solid fraction", "(random sequential packing)"),
            ("drive.sigma_n_pa", d.sigma_n_pa, Above(0.0), "stress", "Pa"),
            // The time step follows the Hertz contact time at V, tc ∝ V^(-1/5): at
            // V = 5e-324 m/s it was 2e59 s and the first steps made NaN.
            ("drive.shear_velocity_m_per_s", d.shear_velocity_m_per_s, AtLeast(MIN_SPEED), "speed", "m/s"),
            ("drive.servo_max_speed_ratio", d.servo_max_speed_ratio, OpenClosed(0.0, 1.0),
                "fraction", "of the shear velocity"),
            // Below V·dt/h0 (~4e-4 strain, one step) the lid's drag per step reaches 1 and the
            // cell refuses it, naming this key; above ~1e3 the drag is σn·A/V at every state of
            // the paper (M·V²/(σn·A·h0) ≤ 40), as unset, so a larger value is a typo.
            ("drive.servo_relaxation_strain", d.servo_relaxation_strain.unwrap_or(1.0),
                OpenClosed(0.0, 1.0e3), "strain",
                "(nominal strain over which the lid's momentum relaxes), or unset"),
            // The same bounds: below one step's strain the law's mass makes the drag per
            // step reach 1 (refused by the cell, naming this key); above ~1e3 the mass is M
            // at every state of the paper, as unset.
            ("drive.servo_inertia_strain", d.servo_inertia_strain.unwrap_or(1.0),
                OpenClosed(0.0, 1.0e3), "strain",
                "(nominal strain over which the lid's momentum relaxes), or unset"),
            ("time.steps_per_contact", t.steps_per_contact, AtLeast(5.0), "step count", ""),
            ("time.impact_speed_m_per_s", t.impact_speed_m_per_s, AtLeast(0.0), "speed",
                "m/s (0: the shear velocity)"),
            ("time.skin_d", t.skin_d, OpenClosed(0.0, 1.0), "skin", "(in d)"),
            ("time.max_overlap_ratio", t.max_overlap_ratio, OpenClosed(0.0, 0.5), "fraction",
                "of the smaller radius"),
            ("measure.sample_every_strain", s.sample_every_strain, Above(0.0), "strain", ""),
            ("measure.min_strain", s.min_strain, AtLeast(0.0), "strain", ""),
            ("measure.tol_shear_rate_rel", s.tol_shear_rate_rel, Above(0.0), "relative error", ""),
            ("measure.tol_void_ratio_rel", s.tol_void_ratio_rel, Above(0.0), "relative error", ""),
            ("measure.max_strain", s.max_strain, Above(s.min_strain), "strain",
                "(measure.min_strain)"),
            // Up to a year: a larger number is a typo, and NaN or infinity says nothing.
            ("checkpoint.every_minutes", self.checkpoint.every_minutes, Closed(0.0, 525_600.0),
                "wall time", "minutes (0: no checkpoint by time)"),
        ];
        for (key, v, bound, noun, unit) in rows {
            range(key, v, bound, noun, unit)?;
        }
        // Too fast for Hertz contact: a head-on impact of two equal spheres at speed v
        // overlaps by δ/R = ((5√2π/8) ρ v² / E*)^(2/5) (δmax = (15 m* v² / (16 E* √R*))^(2/5),
        // `engine::contact::hertz_max_overlap`, with m* = (2/3)πR³ρ, R* = R/2,
        // E* = E / (2(1 − ν²))), whatever R. At δ/R = 1/2, the largest
        // time.max_overlap_ratio allowed, paper Eq. 1a is far outside its small-overlap
        // validity and the first impacts end the run as unstable (V = 9.2e18 m/s ran on,
        // its time step 1e-9 of the intended one, to a sphere with no particle in it). For
        // the paper's polystyrene that is 326.8 m/s, above its fastest cell (204 m/s).
        let e_star = m.young_pa / (2.0 * (1.0 - m.poisson * m.poisson));
        let ratio = 0.5f64;
        let v_max = (ratio.powf(2.5) * 8.0 * e_star
            / (5.0 * 2f64.sqrt() * std::f64::consts::PI * m.density_kg_m3))
            .sqrt();
        let too_fast = |key: &str, v: f64| {
            check(
                v <= v_max,
                key,
                show(v),
                &format!(
                    "a speed <= {} m/s for this material: faster, a head-on impact of two \
                     particles overlaps them by more than half their radius (the largest \
                     time.max_overlap_ratio), far beyond the small overlaps Hertz contact \
                     (paper Eq. 1a) holds for; the limit is 0.252 √(E*/ρ), E* = \
                     material.young_pa / (2 (1 − material.poisson²))",
                    // Rounded down: the value shown is allowed.
                    show((v_max * 10.0).floor() / 10.0)
                ),
            )
        };
        too_fast("drive.shear_velocity_m_per_s", d.shear_velocity_m_per_s)?;
        too_fast("time.impact_speed_m_per_s", t.impact_speed_m_per_s)?;
        // An explicit impact speed sets the time step as V does (0 means V).
        let imp = t.impact_speed_m_per_s;
        check(
            imp == 0.0 || imp >= MIN_SPEED,
            "time.impact_speed_m_per_s",
            show(imp),
            &format!(
                "0 (the shear velocity) or a speed >= {} m/s",
                show(MIN_SPEED)
            ),
        )?;
        // Batch means need a sample in every batch of the measuring window.
        let window = (s.max_strain - s.min_strain) / s.batches as f64;
        // The largest measurement sphere: with the largest particle it must fit in half a
        // periodic length (the minimum image of `measure::geometry`), and it must fit
        // between the platforms.
        let half_l = c.lx_d.min(c.ly_d) / 2.0;
        let r_max = (half_l - p.dmax_ratio / 2.0).min(c.height_d / 2.0);
        let r = s.sphere_radius_d;
        let o = s.sphere_center_d;
        let inside = |o: [f64; 3]| {
            o.iter()
                .zip([c.lx_d, c.ly_d, c.height_d])
                .all(|(&x, l)| x >= 0.0 && x <= l)
        };
        // An off-centre sphere must still clear both platforms, z = 0 and z = height_d.
        let clear = match (o, r) {
            (Some([_, _, z]), Some(r)) => z - r >= 0.0 && z + r <= c.height_d,
            _ => true,
        };
        let o_shown = o.map_or(String::new(), |o| {
            format!("[{}, {}, {}]", show(o[0]), show(o[1]), show(o[2]))
        });
        let r_shown = r.map_or(String::new(), show);
        let (lo_n, hi_n) = (min_particles(c.lx_d, c.ly_d), max_particles());
        #[rustfmt::skip]
        let rules = [
            (s.batches >= 4, "measure.batches", s.batches.to_string(), "a count >= 4".to_string()),
            (p.dmin_ratio < p.dmax_ratio, "particles.dmin_ratio", show(p.dmin_ratio),
                format!("a ratio below particles.dmax_ratio ({})", show(p.dmax_ratio))),
        ];
        for (ok, key, value, allowed) in rules {
            check(ok, key, value, &allowed)?;
        }
        periodic_lengths(self)?;
        model(self)?;
        frozen_platforms(self)?;
        if let Some([nx, ny]) = c.platform_lattice {
            // The builder lays nx · ny sites a side; 1000 a row is far past any cell here.
            check(
                (1..=1000).contains(&nx) && (1..=1000).contains(&ny) && c.particles > 2 * nx * ny,
                "cell.platform_lattice",
                format!("[{nx}, {ny}]"),
                &format!(
                    "[nx, ny], each in 1..=1000, with cell.particles = {} more than the 2 nx ny \
                     platform particles",
                    c.particles
                ),
            )?;
        }
        if lo_n > hi_n.count {
            // The platforms alone would not fit: the cell is too large, whatever the count.
            let key = if c.lx_d >= c.ly_d {
                "cell.lx_d"
            } else {
                "cell.ly_d"
            };
            let v = c.lx_d.max(c.ly_d);
            check(
                false,
                key,
                show(v),
                &format!(
                "a length whose platforms fit in memory: 2 × round(cell.lx_d) × round(cell.ly_d) \
                 + 1 <= {} particles ({}, {}, about {BYTES_PER_PARTICLE} B a particle)",
                hi_n.count, gib(hi_n.memory_bytes as f64), hi_n.source),
            )?;
        }
        #[rustfmt::skip]
        let rules = [
            (c.particles >= lo_n && c.particles <= hi_n.count, "cell.particles",
                c.particles.to_string(), particles_allowed(c, lo_n, &hi_n)),
            (c.height_d > 2.0 * p.dmax_ratio, "cell.height_d", show(c.height_d),
                format!("a height > 2 × particles.dmax_ratio = {} (in d), the platforms' \
                    clearance: the lid starts at the larger of cell.height_d and the packing's \
                    height, which is never below it", show(2.0 * p.dmax_ratio))),
            (s.sample_every_strain <= window, "measure.sample_every_strain",
                show(s.sample_every_strain),
                format!("a strain <= (max_strain - min_strain) / batches = {}", show(window))),
            (o.is_none_or(inside), "measure.sphere_center_d", o_shown,
                format!("a point in the cell (in d): x in [0, {}], y in [0, {}], z in [0, {}]",
                    show(c.lx_d), show(c.ly_d), show(c.height_d))),
            (r.is_none_or(|r| r.is_finite() && r > 0.0 && r <= r_max), "measure.sphere_radius_d",
                r_shown.clone(),
                format!("a radius > 0 and <= min(min(cell.lx_d, cell.ly_d)/2 - \
                    particles.dmax_ratio/2, cell.height_d/2) = {} (sphere and largest particle \
                    within half a periodic length)", show(r_max))),
            (clear, "measure.sphere_radius_d", r_shown,
                format!("a radius keeping the sphere centred at z = {} clear of both platforms \
                    (z = 0 and z = cell.height_d)", o.map_or(String::new(), |o| show(o[2])))),
        ];
        for (ok, key, value, allowed) in rules {
            check(ok, key, value, &allowed)?;
        }
        snapshots(self)
    }
}

/// `[model]` against the scene and the material: what the shear cell can switch on, and
/// friction and damping only where the material has them.
fn model(p: &Profile) -> Result<(), ProfileError> {
    let (m, mat) = (&p.model, &p.material);
    check(
        !m.gravity,
        "model.gravity",
        m.gravity,
        "false (the plane-shear cell runs without gravity, paper §2)",
    )?;
    check(
        m.platforms == "particles",
        "model.platforms",
        format!("\"{}\"", m.platforms),
        "\"particles\" (the paper's platforms of particles; rigid walls are the impact \
         scene's, `bagnold collide --wall`)",
    )?;
    check(
        m.friction != Some(true) || mat.friction > 0.0,
        "model.friction",
        true,
        &format!(
            "false or unset while material.friction = {} (friction needs a coefficient > 0)",
            show(mat.friction)
        ),
    )?;
    check(
        m.damping != Some(true) || mat.restitution < 1.0,
        "model.damping",
        true,
        &format!(
            "false or unset while material.restitution = {} (damping needs a restitution < 1)",
            show(mat.restitution)
        ),
    )?;
    check(
        m.local_damping >= 0.0 && m.local_damping < 1.0,
        "model.local_damping",
        show(m.local_damping),
        "a coefficient in [0, 1) (0: off; PFC3D's default is 0.7)",
    )
}

/// The largest `cell.platform_frozen_depth_d`: three layers of d (a rough platform, not a
/// cell filled with frozen particles).
pub const MAX_FROZEN_DEPTH_D: f64 = 3.0;

/// `cell.platform_frozen_depth_d` and `cell.platform_freeze_strain`: a depth in
/// (0, [`MAX_FROZEN_DEPTH_D`]] d, a freeze strain ≥ 0 and finite and below
/// `measure.min_strain` (a window across the freeze would average two cells), and no
/// freeze strain without a depth (it would do nothing). Whether flow is left between the
/// frozen layers is known only when they freeze: the cell refuses a depth that leaves none.
fn frozen_platforms(p: &Profile) -> Result<(), ProfileError> {
    let c = &p.cell;
    if let Some(depth) = c.platform_frozen_depth_d {
        check(
            depth.is_finite() && depth > 0.0 && depth <= MAX_FROZEN_DEPTH_D,
            "cell.platform_frozen_depth_d",
            show(depth),
            &format!(
                "a depth > 0 and <= {MAX_FROZEN_DEPTH_D} (in d) from a platform's centre plane"
            ),
        )?;
    }
    if let Some(strain) = c.platform_freeze_strain {
        check(
            strain.is_finite() && (0.0..=1e6).contains(&strain),
            "cell.platform_freeze_strain",
            show(strain),
            "a strain in [0, 1e6] from the fresh packing",
        )?;
        check(
            c.platform_frozen_depth_d.is_some(),
            "cell.platform_freeze_strain",
            show(strain),
            "unset unless cell.platform_frozen_depth_d is set (the strain at which those \
             platforms freeze)",
        )?;
    }
    if c.platform_frozen_depth_d.is_some() {
        let at = c
            .platform_freeze_strain
            .unwrap_or(super::schema::DEFAULT_FREEZE_STRAIN);
        check(
            at < p.measure.min_strain,
            "cell.platform_freeze_strain",
            show(at),
            &format!(
                "a strain below measure.min_strain = {} (the platforms freeze before the \
                 window; unset: {})",
                show(p.measure.min_strain),
                show(super::schema::DEFAULT_FREEZE_STRAIN)
            ),
        )?;
    }
    Ok(())
}

/// The platform lattice of a cell side, as `scene::shear_cell::build` lays it:
/// round(length in d) sites, at least one.
fn lattice_sites(l_d: f64) -> f64 {
    l_d.round().max(1.0)
}

/// The fewest particles a cell of `lx_d` × `ly_d` takes: more than its two platforms of
/// round(lx_d) · round(ly_d) particles each (the builder's rule), and at least 50.
/// Snapshots a run may write at most by strain: each holds about 158 B a particle.
const MAX_SNAPSHOTS: f64 = 1e5;

/// `output.snapshots_every_*`, each in range.
fn snapshots(p: &Profile) -> Result<(), ProfileError> {
    let o = &p.output;
    if let Some(every) = o.snapshots_every_strain {
        let lo = p.measure.max_strain / MAX_SNAPSHOTS;
        check(
            every.is_finite() && every >= lo,
            "output.snapshots_every_strain",
            show(every),
            &format!(
                "a strain >= measure.max_strain / {} = {} (at most {} snapshots a run)",
                show(MAX_SNAPSHOTS),
                show(lo),
                show(MAX_SNAPSHOTS)
            ),
        )?;
    }
    if let Some(every) = o.snapshots_every_steps {
        check(
            every >= 1,
            "output.snapshots_every_steps",
            every,
            "a step count >= 1",
        )?;
    }
    Ok(())
}

fn min_particles(lx_d: f64, ly_d: f64) -> usize {
    let platforms = 2.0 * lattice_sites(lx_d) * lattice_sites(ly_d);
    // Saturates for lattices no machine could hold; `max_particles` refuses those.
    (platforms as usize).saturating_add(1).max(50)
}

/// Estimated bytes a particle takes in a run: the store's columns (21 f64 hot, 5 f64 cold,
/// kind u8, material and group u16, id u32: `engine::store`), about 8 neighbour pairs of
/// the Verlet list (i, j u32) with their shear histories (4 f64), about 4 recorded contacts
/// (`ContactRecord`: 2 u32, 9 f64) and the builder's and the reorder's scratch (radii,
/// positions, Morton keys, a permuted column: 7 × 8 B).
pub(super) const BYTES_PER_PARTICLE: u64 = (21 + 5) * 8 + 1 + 2 + 2 + 4 // store
    + 8 * (2 * 4 + 4 * 8) // neighbour pairs and histories
    + 4 * (2 * 4 + 9 * 8) // contact records
    + 7 * 8; // scratch

/// Memory assumed where /proc/meminfo cannot be read: 64 GiB.
pub(super) const FALLBACK_MEMORY_BYTES: u64 = 64 << 30;

/// The most particles that fit in memory, with the memory and where it was read.
pub(super) struct ParticleCap {
    pub count: usize,
    pub memory_bytes: u64,
    pub source: &'static str,
}

/// The machine's memory (MemTotal of /proc/meminfo, else [`FALLBACK_MEMORY_BYTES`]) over
/// [`BYTES_PER_PARTICLE`].
pub(super) fn max_particles() -> ParticleCap {
    let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|t| {
        let line = t.lines().find(|l| l.starts_with("MemTotal:"))?;
        let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kb.saturating_mul(1024))
    });
    let (memory_bytes, source) = match total {
        Some(b) if b > 0 => (b, "MemTotal in /proc/meminfo"),
        _ => (
            FALLBACK_MEMORY_BYTES,
            "the fixed cap where /proc/meminfo is unreadable",
        ),
    };
    let count = usize::try_from(memory_bytes / BYTES_PER_PARTICLE).unwrap_or(usize::MAX);
    ParticleCap {
        count,
        memory_bytes,
        source,
    }
}

fn gib(bytes: f64) -> String {
    format!("{:.1} GiB", bytes / f64::from(1u32 << 30))
}

/// The allowed range of `cell.particles`, with the memory the count would take when that
/// is what it breaks.
fn particles_allowed(c: &super::CellSpec, lo: usize, hi: &ParticleCap) -> String {
    let (nx, ny) = (lattice_sites(c.lx_d), lattice_sites(c.ly_d));
    let mut s = format!(
        "a count in [{lo}, {}], platforms included: at least 50 and more than the 2 × {} × {} \
         platform particles (round(cell.lx_d) × round(cell.ly_d) each side), and at most what \
         fits in {} ({}) at about {BYTES_PER_PARTICLE} B a particle",
        hi.count,
        show(nx),
        show(ny),
        gib(hi.memory_bytes as f64),
        hi.source,
    );
    if c.particles > hi.count {
        let need = c.particles as f64 * BYTES_PER_PARTICLE as f64;
        s.push_str(&format!(
            "; {} particles would take {}",
            c.particles,
            gib(need)
        ));
    }
    s
}

/// The neighbour grid's rule (`engine::neighbor::grid`): each periodic length at least
/// twice the interaction range, the largest diameter plus the skin, so every pair has one
/// image in range. A cell too small for even the smallest particles is the cell's fault;
/// otherwise `particles.dmax_ratio` is too large for it.
fn periodic_lengths(pr: &Profile) -> Result<(), ProfileError> {
    let (p, c, t) = (&pr.particles, &pr.cell, &pr.time);
    let need = |ratio: f64| 2.0 * (ratio + t.skin_d);
    for (key, l) in [("cell.lx_d", c.lx_d), ("cell.ly_d", c.ly_d)] {
        if l < need(p.dmin_ratio) {
            return Err(ProfileError::Invalid {
                key: key.to_string(),
                value: show(l),
                allowed: format!(
                    "a length >= 2 × (particles.dmax_ratio + time.skin_d) = {} (in d), twice \
                     the neighbour search's range (largest diameter + skin)",
                    show(need(p.dmax_ratio))
                ),
            });
        }
    }
    let dmax_hi = c.lx_d.min(c.ly_d) / 2.0 - t.skin_d;
    if p.dmax_ratio > dmax_hi {
        return Err(ProfileError::Invalid {
            key: "particles.dmax_ratio".to_string(),
            value: show(p.dmax_ratio),
            allowed: format!(
                "a ratio in (particles.dmin_ratio, min(cell.lx_d, cell.ly_d)/2 - time.skin_d] = \
                 ({}, {}], or a cell with min(cell.lx_d, cell.ly_d) >= 2 × \
                 (particles.dmax_ratio + time.skin_d) = {}: the neighbour search needs each \
                 periodic length >= 2 × (largest diameter + skin)",
                show(p.dmin_ratio),
                show(dmax_hi),
                show(need(p.dmax_ratio))
            ),
        });
    }
    Ok(())
}
