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

/// Call `keep(q)`, in ascending order, for each pair `q` of `(gi[q], gj[q])` that passes
/// [`within`]: blocks of `L::WIDTH` pairs, then the rest one at a time.
#[inline(always)]
pub fn select_within<L: Real>(
    pos: &Vec3Cols,
    radius: &[f64],
    domain: &Domain,
    margin: f64,
    gi: &[u32],
    gj: &[u32],
    mut keep: impl FnMut(usize),
) {
    let w = L::WIDTH;
    let full = gi.len() / w * w;
    for b in (0..full).step_by(w) {
        let mut mask = within::<L>(pos, radius, domain, margin, &gi[b..b + w], &gj[b..b + w]);
        while mask != 0 {
            keep(b + mask.trailing_zeros() as usize);
            mask &= mask - 1;
        }
    }
    for q in full..gi.len() {
        if within::<f64>(pos, radius, domain, margin, &gi[q..q + 1], &gj[q..q + 1]) != 0 {
            keep(q);
        }
    }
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

/// Call `keep(q)`, in ascending order, for each pair `q` that passes [`within_rec`]:
/// blocks of `L::WIDTH` pairs, then the rest one at a time.
#[inline(always)]
pub fn select_within_rec<L: Real>(
    rec: &[[f64; 4]],
    domain: &Domain,
    margin: f64,
    gi: &[u32],
    gj: &[u32],
    mut keep: impl FnMut(usize),
) {
    let w = L::WIDTH;
    let full = gi.len() / w * w;
    for b in (0..full).step_by(w) {
        let mut mask = within_rec::<L>(rec, domain, margin, &gi[b..b + w], &gj[b..b + w]);
        while mask != 0 {
            keep(b + mask.trailing_zeros() as usize);
            mask &= mask - 1;
        }
    }
    for q in full..gi.len() {
        if within_rec::<f64>(rec, domain, margin, &gi[q..q + 1], &gj[q..q + 1]) != 0 {
            keep(q);
        }
    }
}
