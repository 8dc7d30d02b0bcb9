//! The one distance test of the pair search: are two spheres closer than the sum of their
//! radii plus a margin? The neighbour build asks it with the skin as margin, the force
//! pass's filter with none. Written once over [`Real`], so the scalar reference (`f64`)
//! and the SIMD lanes evaluate the same arithmetic in the same order and give the same
//! answers bit for bit.

use crate::engine::domain::Domain;
use crate::engine::real::{dot, Real, V3};
use crate::engine::store::Vec3Cols;

/// Bit `l` set where pair `(gi[l], gj[l])` (one per lane of `R`) has its centres closer
/// than `r_i + r_j + margin` (minimum image).
#[inline(always)]
pub fn within<R: Real>(
    pos: &Vec3Cols,
    radius: &[f64],
    domain: &Domain,
    margin: f64,
    gi: &[u32],
    gj: &[u32],
) -> u32 {
    // Written out, not as closures: a closure is a function of its own, compiled without
    // the SIMD path's target features (see `engine::simd`).
    let xi = [
        R::gather(&pos.x, gi),
        R::gather(&pos.y, gi),
        R::gather(&pos.z, gi),
    ];
    let xj = [
        R::gather(&pos.x, gj),
        R::gather(&pos.y, gj),
        R::gather(&pos.z, gj),
    ];
    let (ri, rj) = (R::gather(radius, gi), R::gather(radius, gj));
    R::bitmask(near(domain, margin, xi, ri, xj, rj))
}

/// The distance test on loaded lanes: `|min_image(xᵢ − xⱼ)|² < (rᵢ + rⱼ + margin)²`.
/// Every caller evaluates this one expression, whether its lanes were gathered or loaded
/// from consecutive particles, so the answers agree bit for bit.
#[inline(always)]
pub fn near<R: Real>(domain: &Domain, margin: f64, xi: V3<R>, ri: R, xj: V3<R>, rj: R) -> R::Mask {
    let d = domain.min_image([xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]]);
    let cut = ri + rj + R::splat(margin);
    dot(d, d).lt(cut * cut)
}

/// [`within`] with each particle's x, y, z and radius read from one record of four
/// ([`Real::gather4`]): the same values, so the same answers bit for bit.
#[inline(always)]
pub fn within_rec<R: Real>(
    rec: &[[f64; 4]],
    domain: &Domain,
    margin: f64,
    gi: &[u32],
    gj: &[u32],
) -> u32 {
    let [xi, yi, zi, ri] = R::gather4(rec, gi);
    let [xj, yj, zj, rj] = R::gather4(rec, gj);
    R::bitmask(near(domain, margin, [xi, yi, zi], ri, [xj, yj, zj], rj))
}

/// Where a distance test reads the spheres from: the position and radius columns
/// ([`within`]), or one record of four per particle ([`within_rec`]).
pub trait Spheres {
    /// Bit `l` set where pair `(gi[l], gj[l])` is closer than `r_i + r_j + margin`.
    fn within<R: Real>(&self, domain: &Domain, margin: f64, gi: &[u32], gj: &[u32]) -> u32;
}

/// The position and radius columns.
pub struct Columns<'a> {
    pub pos: &'a Vec3Cols,
    pub radius: &'a [f64],
}

impl Spheres for Columns<'_> {
    #[inline(always)]
    fn within<R: Real>(&self, domain: &Domain, margin: f64, gi: &[u32], gj: &[u32]) -> u32 {
        within::<R>(self.pos, self.radius, domain, margin, gi, gj)
    }
}

/// Each particle's (x, y, z, r) as one record.
pub struct Records<'a>(pub &'a [[f64; 4]]);

impl Spheres for Records<'_> {
    #[inline(always)]
    fn within<R: Real>(&self, domain: &Domain, margin: f64, gi: &[u32], gj: &[u32]) -> u32 {
        within_rec::<R>(self.0, domain, margin, gi, gj)
    }
}

/// Call `keep(q)`, in ascending order, for each pair `q` of `(gi[q], gj[q])` whose spheres
/// (read from `s`) are within `margin`: blocks of `L::WIDTH` pairs, then the rest one at
/// a time.
#[inline(always)]
pub fn select_within<L: Real, S: Spheres>(
    s: &S,
    domain: &Domain,
    margin: f64,
    gi: &[u32],
    gj: &[u32],
    mut keep: impl FnMut(usize),
) {
    let w = L::WIDTH;
    let full = gi.len() / w * w;
    for b in (0..full).step_by(w) {
        let mut mask = s.within::<L>(domain, margin, &gi[b..b + w], &gj[b..b + w]);
        while mask != 0 {
            keep(b + mask.trailing_zeros() as usize);
            mask &= mask - 1;
        }
    }
    for q in full..gi.len() {
        if s.within::<f64>(domain, margin, &gi[q..q + 1], &gj[q..q + 1]) != 0 {
            keep(q);
        }
    }
}
