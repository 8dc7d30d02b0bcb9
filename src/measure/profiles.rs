//! Profiles across the gap: the flow in horizontal slabs between the two platforms.
//!
//! The span from the bottom platform's centre plane to the lid's is cut into `bins` slabs
//! of equal height; the bins move and stretch with the lid (a bin is a fixed fraction ζ of
//! the platform-to-platform height h), so the lid's breathing does not smear the profile
//! next to it. Per bin and sample (`Row`):
//! - solid fraction φ: the flow particles' volume cut by the slab, exactly (a sphere
//!   sliced by two planes, [`slab_volume_m3`]), over the slab's volume A·w;
//! - mean velocity u = Σ wᵢ mᵢ vᵢ / Σ wᵢ mᵢ, wᵢ the fraction of particle i's volume in the
//!   slab (mass weighted); granular temperature per component T_a = Σ wᵢ mᵢ (v_a − u_a)² /
//!   Σ wᵢ mᵢ (m²/s², fluctuations about the bin's own mean in that sample);
//! - kinetic stress σᵏ_ab = Σ wᵢ mᵢ δv_a δv_b / (A·w) and contact stress σᶜ_ab =
//!   Σ_c λ_c f_a l_b / (A·w) (Christoffersen et al. 1981; f the force on i, l = xᵢ − xⱼ),
//!   each contact weighted by the fraction λ_c of its branch segment's height inside the
//!   slab: the top-hat coarse-graining along the branch (Goldhirsch 2010), as the
//!   measurement sphere uses ([`crate::measure::sample`]). With it a slab's σᶜzz is the mean
//!   over the slab of the force per area crossing horizontal planes, so in a static cell it
//!   equals the lid's stress in every bin. Every recorded contact counts, platform contacts
//!   included; τxz is the symmetrised σxz, compression positive as everywhere;
//! - coordination number: the flow particles' contact counts, volume weighted (wᵢ);
//! - the void ratio of two regions, computed directly by slicing: the gap between the
//!   platform layers, [bottom + d/2, lid − d/2] (d the nominal diameter), and its central
//!   third.
//!
//! Only flow particles count in φ, u, T and σᵏ (the platforms are the walls). A bin
//! without flow mass in a sample has no u, T or coordination there (NaN, left out of
//! that bin's means).

use serde::{Deserialize, Serialize};

use crate::measure::batch_means;
use crate::scene::shear_cell::{ShearCell, FLOW};

/// Bins at the run's start per nominal diameter d: bins of d/4 then, which stay at d/2 or
/// finer unless the gap doubles.
pub const BINS_PER_D: f64 = 4.0;

/// Volume (m³) of a sphere of radius `r` centred at height `zc` between the planes
/// z = `z0` and z = `z1` (z0 ≤ z1): the difference of two caps, V(t) = π (r + t)² (2r − t)/3
/// the part below the plane at height t above the centre (t clamped to [−r, r]).
pub fn slab_volume_m3(r: f64, zc: f64, z0: f64, z1: f64) -> f64 {
    if z1 <= zc - r || z0 >= zc + r {
        return 0.0;
    }
    below(r, zc, z1) - below(r, zc, z0)
}

/// The part (m³) of a sphere of radius `r` centred at height `zc` below the plane at `z`.
fn below(r: f64, zc: f64, z: f64) -> f64 {
    let t = (z - zc).clamp(-r, r);
    std::f64::consts::PI * (r + t) * (r + t) * (2.0 * r - t) / 3.0
}

/// One bin of one sample (see the module doc for each definition).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct BinSample {
    /// Solid fraction φ.
    pub solid_fraction: f64,
    /// Mass-weighted mean velocity in x (m/s); NaN without flow mass.
    pub vx_m_per_s: f64,
    /// Granular temperature per component (m²/s²); NaN without flow mass.
    pub temp_m2_per_s2: [f64; 3],
    /// σzz, contact part (Pa).
    pub sigma_zz_contact_pa: f64,
    /// σzz, kinetic part (Pa).
    pub sigma_zz_kinetic_pa: f64,
    /// σxz (symmetrised), contact part (Pa).
    pub sigma_xz_contact_pa: f64,
    /// σxz, kinetic part (Pa).
    pub sigma_xz_kinetic_pa: f64,
    /// Contacts per flow particle, volume weighted; NaN without flow.
    pub coordination_number: f64,
}

/// One sample's profile.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Row {
    /// z of the bottom platform's centre plane (m).
    pub bottom_z_m: f64,
    /// The platform-to-platform height h (m).
    pub height_m: f64,
    /// The bins, bottom to top, each h / bins high.
    pub bins: Vec<BinSample>,
    /// Solid fraction of the gap between the platform layers, [bottom + d/2, lid − d/2].
    pub gap_solid_fraction: f64,
    /// Solid fraction of the gap's central third.
    pub central_solid_fraction: f64,
}

/// The flow's solid volume (m³) between the planes `z0` and `z1`, by slicing.
pub fn solid_between(cell: &ShearCell, z0: f64, z1: f64) -> f64 {
    let (h, c) = (&cell.sim.particles.hot, &cell.sim.particles.cold);
    (0..cell.sim.particles.len())
        .filter(|&i| c.group[i] == FLOW)
        .map(|i| slab_volume_m3(c.radius[i], h.pos.z[i], z0, z1))
        .sum()
}

/// The gap between the platform layers, [bottom + d/2, lid − d/2] (m), and past any frozen
/// layer on them.
fn gap(cell: &ShearCell) -> (f64, f64) {
    let half = 0.5 * cell.spec.d_m + cell.frozen_reach;
    (cell.bottom_z + half, cell.lid_z - half)
}

/// The profile of the cell now in `bins` bins. The last step must have recorded its
/// contacts (as for [`crate::measure::sample`]).
pub fn profile_row(cell: &ShearCell, bins: usize) -> Row {
    let sim = &cell.sim;
    let (h, c) = (&sim.particles.hot, &sim.particles.cold);
    let (z_b, height) = (cell.bottom_z, cell.height());
    let w = height / bins as f64;
    let bin_of = |z: f64| (((z - z_b) / w).floor().max(0.0) as usize).min(bins - 1);
    let edge = |k: usize| z_b + k as f64 * w;
    let n = sim.particles.len();

    // Contacts per particle, for the coordination number.
    let mut count = vec![0u32; n];
    for rec in &sim.contacts {
        count[rec.i as usize] += 1;
        if let Some(j) = count.get_mut(rec.j as usize) {
            *j += 1;
        }
    }

    // First pass: mass, momentum, volume and contacts per bin.
    let mut mass = vec![0.0; bins];
    let mut mom = vec![[0.0; 3]; bins];
    let mut solid = vec![0.0; bins];
    let mut coord = vec![0.0; bins];
    // (particle, bin, weight) of every particle's share of a bin, for the second pass.
    let mut shares: Vec<(usize, usize, f64)> = Vec::with_capacity(6 * n);
    for i in (0..n).filter(|&i| c.group[i] == FLOW) {
        let (r, zc) = (c.radius[i], h.pos.z[i]);
        let vol = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let v = h.vel.get(i);
        let k0 = bin_of(zc - r);
        // Each slab the difference of the caps below its two planes, each cap computed once.
        let mut lower = below(r, zc, edge(k0));
        for k in k0..=bin_of(zc + r) {
            let upper = below(r, zc, edge(k + 1));
            let s = upper - lower;
            lower = upper;
            if s <= 0.0 {
                continue;
            }
            let wi = s / vol;
            solid[k] += s;
            mass[k] += wi * c.mass[i];
            for a in 0..3 {
                mom[k][a] += wi * c.mass[i] * v[a];
            }
            coord[k] += s * count[i] as f64;
            shares.push((i, k, wi));
        }
    }
    let mean_v: Vec<[f64; 3]> = (0..bins).map(|k| mom[k].map(|p| p / mass[k])).collect();
    // Second pass: fluctuations about each bin's mean.
    let mut fluct = vec![[0.0; 4]; bins]; // Σ w m δv_x², δv_y², δv_z², δv_x δv_z
    for &(i, k, wi) in &shares {
        let v = h.vel.get(i);
        let u = mean_v[k];
        let d = [v[0] - u[0], v[1] - u[1], v[2] - u[2]];
        let wm = wi * c.mass[i];
        fluct[k][0] += wm * d[0] * d[0];
        fluct[k][1] += wm * d[1] * d[1];
        fluct[k][2] += wm * d[2] * d[2];
        fluct[k][3] += wm * d[0] * d[2];
    }
    // Contact stress, each contact's share λ of its branch's height in each slab.
    let mut szz = vec![0.0; bins];
    let mut sxz = vec![0.0; bins];
    for rec in &sim.contacts {
        let (f, l) = (rec.force, rec.branch);
        if l[2] == 0.0 {
            continue; // a horizontal branch carries no σzz or σxz
        }
        let zi = h.pos.z[rec.i as usize];
        let (lo, hi) = (zi.min(zi - l[2]), zi.max(zi - l[2]));
        for k in bin_of(lo)..=bin_of(hi) {
            let lam = (hi.min(edge(k + 1)) - lo.max(edge(k))).max(0.0) / (hi - lo);
            szz[k] += lam * f[2] * l[2];
            sxz[k] += lam * 0.5 * (f[0] * l[2] + f[2] * l[0]);
        }
    }
    let slab = cell.area() * w;
    let rows = (0..bins)
        .map(|k| {
            let t = |a: usize| fluct[k][a] / mass[k];
            BinSample {
                solid_fraction: solid[k] / slab,
                vx_m_per_s: mean_v[k][0],
                temp_m2_per_s2: [t(0), t(1), t(2)],
                sigma_zz_contact_pa: szz[k] / slab,
                sigma_zz_kinetic_pa: fluct[k][2] / slab,
                sigma_xz_contact_pa: sxz[k] / slab,
                sigma_xz_kinetic_pa: fluct[k][3] / slab,
                coordination_number: if solid[k] > 0.0 {
                    coord[k] / solid[k]
                } else {
                    f64::NAN
                },
            }
        })
        .collect();
    let (g0, g1) = gap(cell);
    let third = (g1 - g0) / 3.0;
    Row {
        bottom_z_m: z_b,
        height_m: height,
        bins: rows,
        gap_solid_fraction: solid_between(cell, g0, g1) / (cell.area() * (g1 - g0)),
        central_solid_fraction: solid_between(cell, g0 + third, g1 - third) / (cell.area() * third),
    }
}

/// A run's profile rows from the start of its steady window (what a run's state keeps, and
/// a checkpoint with it).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Series {
    /// Bins across the gap, fixed for the run.
    pub bins: usize,
    /// Index (into the run's samples) of the first row kept.
    first: usize,
    rows: Vec<Row>,
}

impl Series {
    /// An empty series of `bins` bins.
    pub fn new(bins: usize) -> Self {
        Self {
            bins,
            first: 0,
            rows: Vec::new(),
        }
    }

    /// The bins for a cell at the start of a run: [`BINS_PER_D`] per d of its height.
    pub fn bins_for(cell: &ShearCell) -> usize {
        ((cell.height() / cell.spec.d_m) * BINS_PER_D)
            .ceil()
            .max(1.0) as usize
    }

    /// The rows kept.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// Add the cell's profile now as the sample of index `k`.
    pub fn push(&mut self, cell: &ShearCell, k: usize) {
        self.push_row(profile_row(cell, self.bins), k);
    }

    /// Add a profile row (of this series' bins) as the sample of index `k`, the one after
    /// the last row's.
    pub fn push_row(&mut self, row: Row, k: usize) {
        if self.rows.is_empty() {
            self.first = k;
        }
        debug_assert_eq!(self.first + self.rows.len(), k);
        debug_assert_eq!(row.bins.len(), self.bins);
        self.rows.push(row);
    }

    /// Forget the rows before sample `k` (the window starts there now).
    pub fn drop_before(&mut self, k: usize) {
        let n = k.saturating_sub(self.first).min(self.rows.len());
        self.rows.drain(..n);
        self.first += n;
    }

    /// The rows from sample `k` on.
    fn from(&self, k: usize) -> &[Row] {
        &self.rows[k.saturating_sub(self.first).min(self.rows.len())..]
    }

    /// The window's averages: rows from sample `k0` on, `batches` batches; `d_m` the
    /// nominal diameter, `v_m_per_s` the bottom platform's speed (in −x; the lid's is 0).
    pub fn average(&self, k0: usize, batches: usize, d_m: f64, v_m_per_s: f64) -> Profiles {
        let rows = self.from(k0);
        let bins = self.bins;
        let me = |xs: Vec<f64>| -> (f64, f64) {
            let finite: Vec<f64> = xs.into_iter().filter(|x| x.is_finite()).collect();
            batch_means::batch_means(&finite, batches)
                .map_or((f64::NAN, f64::NAN), |m| (m.mean, m.stderr))
        };
        let bin_rows: Vec<ProfileBin> = (0..bins)
            .map(|k| {
                let zeta = (k as f64 + 0.5) / bins as f64;
                let q = |f: fn(&BinSample) -> f64| -> Estimate {
                    me(rows.iter().map(|r| f(&r.bins[k])).collect()).into()
                };
                let z_lo = me(rows
                    .iter()
                    .map(|r| r.bottom_z_m + k as f64 * r.height_m / bins as f64)
                    .collect())
                .0;
                let z_hi = me(rows
                    .iter()
                    .map(|r| r.bottom_z_m + (k + 1) as f64 * r.height_m / bins as f64)
                    .collect())
                .0;
                let z_bottom = me(rows.iter().map(|r| r.bottom_z_m).collect()).0;
                let phi = q(|b| b.solid_fraction);
                ProfileBin {
                    zeta,
                    z_lo_m: z_lo,
                    z_hi_m: z_hi,
                    z_mid_d: (0.5 * (z_lo + z_hi) - z_bottom) / d_m,
                    solid_fraction: phi,
                    void_ratio: Estimate {
                        mean: (1.0 - phi.mean) / phi.mean,
                        stderr: phi.stderr / (phi.mean * phi.mean),
                    },
                    vx_m_per_s: q(|b| b.vx_m_per_s),
                    temp_m2_per_s2: [
                        q(|b| b.temp_m2_per_s2[0]),
                        q(|b| b.temp_m2_per_s2[1]),
                        q(|b| b.temp_m2_per_s2[2]),
                    ],
                    sigma_zz_contact_pa: q(|b| b.sigma_zz_contact_pa),
                    sigma_zz_kinetic_pa: q(|b| b.sigma_zz_kinetic_pa),
                    sigma_xz_contact_pa: q(|b| b.sigma_xz_contact_pa),
                    sigma_xz_kinetic_pa: q(|b| b.sigma_xz_kinetic_pa),
                    coordination_number: q(|b| b.coordination_number),
                }
            })
            .collect();
        // Per-row derived values, batch-meaned like everything else.
        let e_of = |phi: f64| (1.0 - phi) / phi;
        let gap_e = me(rows.iter().map(|r| e_of(r.gap_solid_fraction)).collect());
        let central_e = me(rows
            .iter()
            .map(|r| e_of(r.central_solid_fraction))
            .collect());
        let fits: Vec<Fit> = rows
            .iter()
            .map(|r| central_fit(r, d_m, v_m_per_s))
            .collect();
        let slip_bottom = me(fits.iter().map(|f| f.slip_bottom).collect());
        let slip_top = me(fits.iter().map(|f| f.slip_top).collect());
        let rate = me(fits.iter().map(|f| f.rate).collect());
        let central_phi = me(rows.iter().map(|r| r.central_solid_fraction).collect()).0;
        let (lo, hi) = loose_layers(&bin_rows, central_phi, d_m);
        let gap_d = match (bin_rows.first(), bin_rows.last()) {
            (Some(a), Some(b)) => (b.z_hi_m - a.z_lo_m) / d_m - 1.0,
            _ => f64::NAN,
        };
        Profiles {
            bins: bin_rows,
            samples: rows.len(),
            derived: Derived {
                void_ratio_gap: gap_e.0,
                void_ratio_gap_stderr: gap_e.1,
                void_ratio_central_third: central_e.0,
                void_ratio_central_third_stderr: central_e.1,
                slip_bottom_m_per_s: slip_bottom.0,
                slip_bottom_m_per_s_stderr: slip_bottom.1,
                slip_top_m_per_s: slip_top.0,
                slip_top_m_per_s_stderr: slip_top.1,
                central_shear_rate_per_s: rate.0,
                central_shear_rate_per_s_stderr: rate.1,
                loose_layer_bottom_d: lo,
                loose_layer_top_d: hi,
                core_width_d: gap_d - lo - hi,
                profile_bins: bins,
            },
        }
    }
}

/// The linear fit of the central part and what it says at the platforms.
struct Fit {
    slip_bottom: f64,
    slip_top: f64,
    rate: f64,
}

/// Least squares u = a + b z over the bins whose centres lie in the central half of the
/// gap between the platform layers, extrapolated to the gap's edges (the platform layers'
/// tops, bottom + d/2 and lid − d/2). Slip is positive when the flow lags its platform:
/// at the bottom u_fit − (−V), at the top 0 − u_fit.
fn central_fit(r: &Row, d_m: f64, v: f64) -> Fit {
    let bins = r.bins.len();
    let w = r.height_m / bins as f64;
    let (g0, g1) = (
        r.bottom_z_m + 0.5 * d_m,
        r.bottom_z_m + r.height_m - 0.5 * d_m,
    );
    let q = 0.25 * (g1 - g0);
    let (mut n, mut sz, mut su, mut szz, mut szu) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (k, b) in r.bins.iter().enumerate() {
        let z = r.bottom_z_m + (k as f64 + 0.5) * w;
        if z >= g0 + q && z <= g1 - q && b.vx_m_per_s.is_finite() {
            n += 1.0;
            sz += z;
            su += b.vx_m_per_s;
            szz += z * z;
            szu += z * b.vx_m_per_s;
        }
    }
    let den = n * szz - sz * sz;
    let slope = (n * szu - sz * su) / den;
    let icpt = (su - slope * sz) / n;
    Fit {
        slip_bottom: icpt + slope * g0 + v,
        slip_top: -(icpt + slope * g1),
        rate: slope,
    }
}

/// The loose boundary layers (in d): from each gap edge inwards, the bins whose mean solid
/// fraction is below [`LOOSE_FRACTION`] of the central third's, up to the first that is
/// not; the width from the gap edge to that bin's near edge. Bins whose centre lies inside
/// a platform layer (within d/2 of its centre plane) are not looked at.
fn loose_layers(bins: &[ProfileBin], central_phi: f64, d_m: f64) -> (f64, f64) {
    let (Some(first), Some(last)) = (bins.first(), bins.last()) else {
        return (f64::NAN, f64::NAN);
    };
    let (g0, g1) = (first.z_lo_m + 0.5 * d_m, last.z_hi_m - 0.5 * d_m);
    let dense = |b: &ProfileBin| b.solid_fraction.mean >= LOOSE_FRACTION * central_phi;
    let mid = |b: &ProfileBin| 0.5 * (b.z_lo_m + b.z_hi_m);
    let lo = bins
        .iter()
        .filter(|b| mid(b) >= g0)
        .find(|b| dense(b))
        .map_or(f64::NAN, |b| (b.z_lo_m - g0).max(0.0) / d_m);
    let hi = bins
        .iter()
        .rev()
        .filter(|b| mid(b) <= g1)
        .find(|b| dense(b))
        .map_or(f64::NAN, |b| (g1 - b.z_hi_m).max(0.0) / d_m);
    (lo, hi)
}

/// A bin is loose when its solid fraction is below this fraction of the central third's.
pub const LOOSE_FRACTION: f64 = 0.9;

/// A window average and its batch-means standard error. NaN where undefined (a bin that
/// never held flow mass, too few samples); JSON writes that as `null`, read back as NaN.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct Estimate {
    /// The mean.
    #[serde(deserialize_with = "nullable")]
    pub mean: f64,
    /// Its standard error.
    #[serde(deserialize_with = "nullable")]
    pub stderr: f64,
}

impl From<(f64, f64)> for Estimate {
    fn from((mean, stderr): (f64, f64)) -> Self {
        Self { mean, stderr }
    }
}

/// An f64 that JSON may hold as `null` (serde_json writes NaN and ±∞ so), read as NaN;
/// binary formats (a checkpoint's postcard) hold the f64 itself.
fn nullable<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    if d.is_human_readable() {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    } else {
        f64::deserialize(d)
    }
}

/// One bin's window averages.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ProfileBin {
    /// Centre of the bin as a fraction of the platform-to-platform height.
    #[serde(deserialize_with = "nullable")]
    pub zeta: f64,
    /// The bin's lower and upper edges, window means (m).
    #[serde(deserialize_with = "nullable")]
    pub z_lo_m: f64,
    /// See `z_lo_m`.
    #[serde(deserialize_with = "nullable")]
    pub z_hi_m: f64,
    /// The bin's centre above the bottom platform's centre plane, in d.
    #[serde(deserialize_with = "nullable")]
    pub z_mid_d: f64,
    /// φ.
    pub solid_fraction: Estimate,
    /// e = (1 − φ)/φ of the mean φ (error propagated).
    pub void_ratio: Estimate,
    /// Mean velocity in x, mass weighted (m/s).
    pub vx_m_per_s: Estimate,
    /// Granular temperature per component x, y, z (m²/s²).
    pub temp_m2_per_s2: [Estimate; 3],
    /// σzz, contact part (Pa).
    pub sigma_zz_contact_pa: Estimate,
    /// σzz, kinetic part (Pa).
    pub sigma_zz_kinetic_pa: Estimate,
    /// σxz (symmetrised), contact part (Pa).
    pub sigma_xz_contact_pa: Estimate,
    /// σxz, kinetic part (Pa).
    pub sigma_xz_kinetic_pa: Estimate,
    /// Contacts per flow particle, volume weighted.
    pub coordination_number: Estimate,
}

/// What the profiles tell the summary (its keys of the same names).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(default)]
pub struct Derived {
    /// e of the gap between the platform layers, [bottom + d/2, lid − d/2].
    #[serde(deserialize_with = "nullable")]
    pub void_ratio_gap: f64,
    /// Its standard error.
    #[serde(deserialize_with = "nullable")]
    pub void_ratio_gap_stderr: f64,
    /// e of the gap's central third.
    #[serde(deserialize_with = "nullable")]
    pub void_ratio_central_third: f64,
    /// Its standard error.
    #[serde(deserialize_with = "nullable")]
    pub void_ratio_central_third_stderr: f64,
    /// Slip at the bottom platform (m/s): the central fit's u at the gap's lower edge
    /// minus the platform's −V (positive when the flow lags the platform).
    #[serde(deserialize_with = "nullable")]
    pub slip_bottom_m_per_s: f64,
    /// Its standard error (m/s).
    #[serde(deserialize_with = "nullable")]
    pub slip_bottom_m_per_s_stderr: f64,
    /// Slip at the lid (m/s): 0 minus the central fit's u at the gap's upper edge.
    #[serde(deserialize_with = "nullable")]
    pub slip_top_m_per_s: f64,
    /// Its standard error (m/s).
    #[serde(deserialize_with = "nullable")]
    pub slip_top_m_per_s_stderr: f64,
    /// The central fit's slope ∂u/∂z (1/s).
    #[serde(deserialize_with = "nullable")]
    pub central_shear_rate_per_s: f64,
    /// Its standard error (1/s).
    #[serde(deserialize_with = "nullable")]
    pub central_shear_rate_per_s_stderr: f64,
    /// Width of the loose layer at the bottom platform, in d (see `loose_layers`).
    #[serde(deserialize_with = "nullable")]
    pub loose_layer_bottom_d: f64,
    /// Width of the loose layer at the lid, in d.
    #[serde(deserialize_with = "nullable")]
    pub loose_layer_top_d: f64,
    /// The gap less both loose layers, in d.
    #[serde(deserialize_with = "nullable")]
    pub core_width_d: f64,
    /// Bins of the profile.
    pub profile_bins: usize,
}

/// A run's profiles over its steady window.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Profiles {
    /// The bins, bottom to top.
    pub bins: Vec<ProfileBin>,
    /// Rows averaged.
    pub samples: usize,
    /// The summary's values derived from them.
    pub derived: Derived,
}

impl Profiles {
    /// `profiles.csv`: one row per bin, each quantity with its `_stderr`.
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "bin,zeta,z_lo_m,z_hi_m,z_mid_d,solid_fraction,solid_fraction_stderr,\
             void_ratio,void_ratio_stderr,vx_m_per_s,vx_m_per_s_stderr,\
             temp_x_m2_per_s2,temp_x_m2_per_s2_stderr,temp_y_m2_per_s2,temp_y_m2_per_s2_stderr,\
             temp_z_m2_per_s2,temp_z_m2_per_s2_stderr,\
             sigma_zz_contact_pa,sigma_zz_contact_pa_stderr,sigma_zz_kinetic_pa,sigma_zz_kinetic_pa_stderr,\
             sigma_xz_contact_pa,sigma_xz_contact_pa_stderr,sigma_xz_kinetic_pa,sigma_xz_kinetic_pa_stderr,\
             coordination_number,coordination_number_stderr\n",
        );
        for (k, b) in self.bins.iter().enumerate() {
            let pairs = [
                b.solid_fraction,
                b.void_ratio,
                b.vx_m_per_s,
                b.temp_m2_per_s2[0],
                b.temp_m2_per_s2[1],
                b.temp_m2_per_s2[2],
                b.sigma_zz_contact_pa,
                b.sigma_zz_kinetic_pa,
                b.sigma_xz_contact_pa,
                b.sigma_xz_kinetic_pa,
                b.coordination_number,
            ];
            s.push_str(&format!(
                "{k},{:.6},{:.9e},{:.9e},{:.4}",
                b.zeta, b.z_lo_m, b.z_hi_m, b.z_mid_d
            ));
            for Estimate { mean: m, stderr: e } in pairs {
                s.push_str(&format!(",{m:.9e},{e:.3e}"));
            }
            s.push('\n');
        }
        s
    }
}
