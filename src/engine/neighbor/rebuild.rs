//! When the list must be rebuilt: the Verlet criterion, sharpened by the flow the scene
//! imposes.

use rayon::prelude::*;

use super::grid::BUILD_CHUNK;
use super::NeighborList;
use crate::engine::domain::Domain;
use crate::engine::real::{Real, V3};
use crate::engine::simd::Kernel;
use crate::engine::store::Vec3Cols;

/// An expected horizontal flow u(z) = u0 + g (z − z0) (x and y components only), e.g.
/// the shear a cell's platforms impose. It changes only how often the list is rebuilt,
/// never which pairs it holds (see [`NeighborList::outgrown`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HorizontalFlow {
    /// Horizontal velocity (x, y) at height `z0` (m/s).
    pub u0: [f64; 2],
    /// Reference height (m).
    pub z0: f64,
    /// d(u_x, u_y)/dz (1/s).
    pub gradient: [f64; 2],
}

/// The squared excess displacement of one particle (or a lane of them) at `p` since the
/// build at `r`, beyond what the flow moved it in time `t` (minimum image).
#[inline(always)]
fn excess2<R: Real>(p: V3<R>, r: V3<R>, flow: &HorizontalFlow, t: f64, domain: &Domain) -> R {
    let s = R::splat;
    let (u0, g, t) = (flow.u0.map(s), flow.gradient.map(s), s(t));
    let zr = r[2] - s(flow.z0);
    let d = [
        p[0] - r[0] - (u0[0] + g[0] * zr) * t,
        p[1] - r[1] - (u0[1] + g[1] * zr) * t,
        p[2] - r[2],
    ];
    let d = domain.min_image(d);
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

/// The largest [`excess2`] over particles `a..b`: blocks of lanes, then the rest one by
/// one. The inner loop each task launches (see [`Real::launch`]).
struct RangeMax<'a> {
    pos: &'a Vec3Cols,
    rp: &'a Vec3Cols,
    flow: &'a HorizontalFlow,
    elapsed: f64,
    domain: &'a Domain,
    span: (usize, usize),
}

impl Kernel for RangeMax<'_> {
    type Out = f64;
    #[inline(always)]
    fn run<L: Real>(self) -> f64 {
        let RangeMax {
            pos,
            rp,
            flow,
            elapsed,
            domain,
            span: (a, b),
        } = self;
        let w = L::WIDTH;
        let full = a + (b - a) / w * w;
        let mut acc = L::splat(0.0);
        for i in (a..full).step_by(w) {
            let p = [L::load(&pos.x, i), L::load(&pos.y, i), L::load(&pos.z, i)];
            let r = [L::load(&rp.x, i), L::load(&rp.y, i), L::load(&rp.z, i)];
            acc = acc.max(excess2(p, r, flow, elapsed, domain));
        }
        let mut m = (0..w).map(|l| acc.lane(l)).fold(0.0, f64::max);
        for i in full..b {
            m = m.max(excess2(pos.get(i), rp.get(i), flow, elapsed, domain));
        }
        m
    }
}

/// How far the particles have moved since the last build, beyond the imposed flow:
/// what decides a rebuild, and bounds how much any listed pair's separation has changed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// The largest excess displacement e_max of any particle.
    pub excess: f64,
    /// |g| t: the flow's shear over the time since the build.
    pub shear: f64,
}

impl NeighborList {
    /// Whether motion `m` ([`Self::motion`]) may have brought a pair outside the list into
    /// contact since the last build (a list never built for these particles has no motion
    /// and always needs a build).
    ///
    /// Without a flow: when some particle has moved more than half the skin. With a
    /// horizontal flow u(z) and the time t since the build, each particle's excess
    /// displacement e = Δx − u(z_build) t is bounded by e_max; a pair not listed was at
    /// least rᵢ + rⱼ + skin apart, it can only touch while |Δz| < 2 r_max, so the flow
    /// moved it by at most |g| t (2 r_max + 2 e_max) relative to its partner, and it is
    /// safe while 2 e_max + |g| t (2 r_max + 2 e_max) < skin. In a sheared cell most of a
    /// particle's motion is the imposed flow, so this rebuilds several times less often.
    pub fn outgrown(&self, m: Motion) -> bool {
        2.0 * m.excess + m.shear * (2.0 * self.rmax + 2.0 * m.excess) >= self.skin
    }

    /// The most any listed pair's separation can have changed after motion `m`: the two
    /// excess displacements, and the flow's shear across their heights at the build,
    /// which differ by less than rᵢ + rⱼ + skin ≤ 2 r_max + skin.
    pub fn pair_bound(&self, m: Motion) -> f64 {
        2.0 * m.excess + m.shear * (2.0 * self.rmax + self.skin)
    }

    /// The particles' motion since the build (`None` if the list was never built for
    /// these particles). Particles in blocks of `L::WIDTH` lanes; in parallel from
    /// `parallel_min` particles. A maximum is exact in any order (the values are never
    /// −0), so every path gives the same answer.
    pub fn motion<L: Real>(
        &self,
        pos: &Vec3Cols,
        domain: &Domain,
        flow: Option<&HorizontalFlow>,
        elapsed: f64,
        parallel_min: usize,
    ) -> Option<Motion> {
        if self.ref_pos.len() != pos.len() || self.builds == 0 {
            return None;
        }
        let flow = flow.copied().unwrap_or(HorizontalFlow {
            u0: [0.0; 2],
            z0: 0.0,
            gradient: [0.0; 2],
        });
        let rp = &self.ref_pos;
        let range_max = |a: usize, b: usize| -> f64 {
            L::launch(RangeMax {
                pos,
                rp,
                flow: &flow,
                elapsed,
                domain,
                span: (a, b),
            })
        };
        let n = pos.len();
        let e2max = if n >= parallel_min {
            (0..n.div_ceil(BUILD_CHUNK))
                .into_par_iter()
                .map(|c| range_max(c * BUILD_CHUNK, ((c + 1) * BUILD_CHUNK).min(n)))
                .reduce(|| 0.0, f64::max)
        } else {
            range_max(0, n)
        };
        let g = flow.gradient;
        Some(Motion {
            excess: e2max.sqrt(),
            shear: (g[0] * g[0] + g[1] * g[1]).sqrt() * elapsed,
        })
    }
}
