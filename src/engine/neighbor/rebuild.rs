//! When the list must be rebuilt: the Verlet criterion, sharpened by a shear flow of the
//! form the scene imposes, fitted to the particles at each build.

use rayon::prelude::*;

use super::grid::BUILD_CHUNK;
use super::NeighborList;
use crate::engine::domain::Domain;
use crate::engine::real::{Real, V3};
use crate::engine::simd::Kernel;
use crate::engine::store::{Kind, Vec3Cols};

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

/// Partial sums of a least-squares line u(z') (both horizontal components) over a range
/// of particles: n, Σz', Σz'², Σu, Σz'u.
#[derive(Clone, Copy, Default)]
struct LineSums {
    n: f64,
    z: f64,
    zz: f64,
    u: [f64; 2],
    zu: [f64; 2],
}

impl LineSums {
    fn add(self, o: Self) -> Self {
        Self {
            n: self.n + o.n,
            z: self.z + o.z,
            zz: self.zz + o.zz,
            u: [self.u[0] + o.u[0], self.u[1] + o.u[1]],
            zu: [self.zu[0] + o.zu[0], self.zu[1] + o.zu[1]],
        }
    }
}

impl HorizontalFlow {
    /// The flow of this one's form that fits the free particles' horizontal velocities
    /// `vel` at heights `pos.z` best in least squares (u = u0 + g (z − z0), z0 kept), or
    /// this flow itself when there are fewer than two free particles, they are all at one
    /// height (a variance below 1e-9 of their mean square about z0) or the fit is not
    /// finite.
    ///
    /// The rebuild test ([`NeighborList::outgrown`]) is a bound for any such flow; the one
    /// the particles follow at the build keeps their excess displacements smallest, so the
    /// list lasts longer than with the flow the scene imposes, from which a sheared
    /// granular layer departs (slip at the platforms, a shear rate of its own). Sums over
    /// fixed chunks of particles added in chunk order (the chunks in parallel from
    /// `parallel_min` particles): the same fit on every path and thread count.
    pub fn fitted(
        &self,
        pos: &Vec3Cols,
        vel: &Vec3Cols,
        kind: &[Kind],
        parallel_min: usize,
    ) -> HorizontalFlow {
        let z0 = self.z0;
        let (z, vx, vy) = (pos.z(), vel.x(), vel.y());
        let sums = |a: usize, b: usize| {
            let mut s = LineSums::default();
            for i in a..b {
                if kind[i] == Kind::Free {
                    let (zr, u) = (z[i] - z0, [vx[i], vy[i]]);
                    s.n += 1.0;
                    s.z += zr;
                    s.zz += zr * zr;
                    for (k, uk) in u.into_iter().enumerate() {
                        s.u[k] += uk;
                        s.zu[k] += zr * uk;
                    }
                }
            }
            s
        };
        // The same chunks, added in the same order, whether they run in parallel or not.
        let n = z.len();
        let chunk = |c: usize| sums(c * BUILD_CHUNK, ((c + 1) * BUILD_CHUNK).min(n));
        let parts: Vec<LineSums> = if n >= parallel_min {
            (0..n.div_ceil(BUILD_CHUNK))
                .into_par_iter()
                .map(chunk)
                .collect()
        } else {
            (0..n.div_ceil(BUILD_CHUNK)).map(chunk).collect()
        };
        let s = parts.into_iter().fold(LineSums::default(), LineSums::add);
        // n² times the heights' variance: none to speak of (against their mean square,
        // beyond rounding) means no slope to fit.
        let det = s.n * s.zz - s.z * s.z;
        if s.n < 2.0 || det.is_nan() || det <= 1e-9 * s.n * s.zz {
            return *self;
        }
        let g = [0, 1].map(|k| (s.n * s.zu[k] - s.z * s.u[k]) / det);
        let u0 = [0, 1].map(|k| (s.u[k] - g[k] * s.z) / s.n);
        if !g.iter().chain(&u0).all(|x| x.is_finite()) {
            return *self;
        }
        HorizontalFlow {
            u0,
            z0,
            gradient: g,
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::rng::Rng;

    const IMPOSED: HorizontalFlow = HorizontalFlow {
        u0: [-3.0, 0.0],
        z0: 0.01,
        gradient: [40.0, 0.0],
    };

    /// `n` particles at random heights whose velocities are `u(z)` plus `noise` times a
    /// random number, every `kinematic_every`-th one kinematic and moving far off the line.
    fn particles(
        n: usize,
        u: impl Fn(f64) -> [f64; 2],
        noise: f64,
        kinematic_every: usize,
    ) -> (Vec3Cols, Vec3Cols, Vec<Kind>) {
        let mut rng = Rng::new(3);
        let (mut pos, mut vel, mut kind) = (Vec3Cols::zeros(0), Vec3Cols::zeros(0), Vec::new());
        for i in 0..n {
            let z = rng.range(0.0, 0.1);
            let k = if kinematic_every > 0 && i % kinematic_every == 0 {
                Kind::Kinematic
            } else {
                Kind::Free
            };
            let w = u(z);
            let off = if k == Kind::Kinematic { 100.0 } else { 0.0 };
            pos.push([rng.range(0.0, 0.1), rng.range(0.0, 0.1), z]);
            vel.push([
                w[0] + off + noise * rng.range(-1.0, 1.0),
                w[1] + noise * rng.range(-1.0, 1.0),
                0.0,
            ]);
            kind.push(k);
        }
        (pos, vel, kind)
    }

    /// Velocities on a line are fitted to it (to rounding), whatever the kinematic
    /// particles do; the reference height is the imposed flow's.
    #[test]
    fn a_line_is_fitted_exactly_and_kinematic_particles_are_left_out() {
        let line = |z: f64| [1.5 + 70.0 * (z - 0.01), -0.5 - 8.0 * (z - 0.01)];
        let (pos, vel, kind) = particles(1000, line, 0.0, 7);
        let f = IMPOSED.fitted(&pos, &vel, &kind, usize::MAX);
        assert_eq!(f.z0, IMPOSED.z0);
        for (got, want) in f.u0.iter().zip([1.5, -0.5]) {
            assert!((got - want).abs() < 1e-12, "u0 {:?}", f.u0);
        }
        for (got, want) in f.gradient.iter().zip([70.0, -8.0]) {
            assert!((got - want).abs() < 1e-9, "gradient {:?}", f.gradient);
        }
    }

    /// Noisy velocities about a line: the fit is within 7 standard errors of it (uniform
    /// noise of σ = 0.58 m/s on 20 000 particles over a 0.1 m column: ≈ 0.007 m/s for u0
    /// at z0, ≈ 0.14 /s for the gradient), and it is the same bits serially and in
    /// parallel chunks (fixed chunks summed in order).
    #[test]
    fn a_noisy_fit_is_near_the_line_and_the_same_on_every_path() {
        let line = |z: f64| [2.0 + 30.0 * (z - 0.01), 0.0];
        let (pos, vel, kind) = particles(20_000, line, 1.0, 0);
        let serial = IMPOSED.fitted(&pos, &vel, &kind, usize::MAX);
        let chunked = IMPOSED.fitted(&pos, &vel, &kind, 1);
        assert_eq!(serial, chunked);
        assert!((serial.u0[0] - 2.0).abs() < 0.05, "{serial:?}");
        assert!((serial.gradient[0] - 30.0).abs() < 1.0, "{serial:?}");
        assert!(serial.gradient[1].abs() < 1.0, "{serial:?}");
    }

    /// No fit without two free particles at different heights: the imposed flow stays.
    #[test]
    fn a_degenerate_set_keeps_the_imposed_flow() {
        let line = |_: f64| [1.0, 0.0];
        // One free particle among kinematic ones.
        let (pos, vel, mut kind) = particles(10, line, 0.3, 1);
        kind[3] = Kind::Free;
        assert_eq!(IMPOSED.fitted(&pos, &vel, &kind, usize::MAX), IMPOSED);
        // All at one height.
        let (mut pos, vel, kind) = particles(10, line, 0.3, 0);
        pos.cols_vec_mut()[2].iter_mut().for_each(|z| *z = 0.05);
        assert_eq!(IMPOSED.fitted(&pos, &vel, &kind, usize::MAX), IMPOSED);
        // None at all.
        let empty = Vec3Cols::zeros(0);
        assert_eq!(IMPOSED.fitted(&empty, &empty, &[], usize::MAX), IMPOSED);
    }
}
