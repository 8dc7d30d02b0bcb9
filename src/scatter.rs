//! Pass 3 of the pair loop (see [`crate::kernel`]): the touching pairs' forces and torques
//! added to their particles, with one floating-point order whatever the thread count.
//!
//! The reference is the serial scatter: zero every particle, then for each touching pair
//! in pair order add +F to i and −F to j. The parallel form gathers by particle instead:
//! a counting sort lists each particle's contacts in pair order (its incidence list), and
//! each particle sums its own list starting from zero — the same additions in the same
//! order, so the same bits, with every particle written by one task.

use rayon::prelude::*;

use crate::kernel::{lane3, PairOut, LANES};
use crate::neighbor::NeighborList;
use crate::real::V3;
use crate::store::Vec3Cols;

/// Particles per task of the parallel gather.
const CHUNK: usize = 4096;

/// Scratch of the by-particle gather, kept between steps to avoid reallocation.
#[derive(Clone, Debug, Default)]
pub struct Incidence {
    /// Contacts of particle p are `entry[start[p]..start[p + 1]]`.
    start: Vec<u32>,
    fill: Vec<u32>,
    /// Touching pair index times two, plus one when the particle is the pair's j.
    entry: Vec<u32>,
}

/// Set `force` (and `torque` when `TORQUE`, else zero it) to the sum of the touching
/// pairs' contributions; `touching[c]`'s results are lane `c % LANES` of `out[c / LANES]`.
/// Serially below `parallel_min` particles, else gathered by particle in parallel; the
/// result is bitwise the same.
#[allow(clippy::too_many_arguments)]
pub fn scatter<const TORQUE: bool>(
    nl: &NeighborList,
    touching: &[u32],
    out: &[PairOut],
    force: &mut Vec3Cols,
    torque: &mut Vec3Cols,
    parallel_min: usize,
    inc: &mut Incidence,
) {
    let n = force.len();
    if !TORQUE {
        torque.fill(0.0);
    }
    if n < parallel_min {
        force.fill(0.0);
        if TORQUE {
            torque.fill(0.0);
        }
        for (c, &k) in touching.iter().enumerate() {
            let (o, l) = (&out[c / LANES], c % LANES);
            let (i, j) = (nl.i[k as usize] as usize, nl.j[k as usize] as usize);
            let f = lane3(&o.force, l);
            force.add(i, f);
            force.add(j, f.map(|x| x * -1.0));
            if TORQUE {
                torque.add(i, lane3(&o.torque_i, l));
                torque.add(j, lane3(&o.torque_j, l));
            }
        }
        return;
    }
    inc.build(nl, touching, n);
    let inc = &*inc;
    let sum = |p: usize| -> (V3<f64>, V3<f64>) {
        let (mut f, mut t) = ([0.0; 3], [0.0; 3]);
        for &e in &inc.entry[inc.start[p] as usize..inc.start[p + 1] as usize] {
            let c = (e >> 1) as usize;
            let (o, l) = (&out[c / LANES], c % LANES);
            let fc = lane3(&o.force, l);
            let (fc, tc) = if e & 1 == 0 {
                (fc, if TORQUE { lane3(&o.torque_i, l) } else { [0.0; 3] })
            } else {
                let tj = if TORQUE { lane3(&o.torque_j, l) } else { [0.0; 3] };
                (fc.map(|x| x * -1.0), tj)
            };
            for d in 0..3 {
                f[d] += fc[d];
                if TORQUE {
                    t[d] += tc[d];
                }
            }
        }
        (f, t)
    };
    let [fx, fy, fz] = force.cols_mut();
    let [tx, ty, tz] = torque.cols_mut();
    fx.par_chunks_mut(CHUNK)
        .zip(fy.par_chunks_mut(CHUNK))
        .zip(fz.par_chunks_mut(CHUNK))
        .zip(tx.par_chunks_mut(CHUNK))
        .zip(ty.par_chunks_mut(CHUNK))
        .zip(tz.par_chunks_mut(CHUNK))
        .enumerate()
        .for_each(|(b, (((((fx, fy), fz), tx), ty), tz))| {
            for q in 0..fx.len() {
                let (f, t) = sum(b * CHUNK + q);
                (fx[q], fy[q], fz[q]) = (f[0], f[1], f[2]);
                if TORQUE {
                    (tx[q], ty[q], tz[q]) = (t[0], t[1], t[2]);
                }
            }
        });
}

impl Incidence {
    /// Counting sort of the touching pairs' ends by particle, in pair order.
    fn build(&mut self, nl: &NeighborList, touching: &[u32], n: usize) {
        self.start.clear();
        self.start.resize(n + 1, 0);
        for &k in touching {
            self.start[nl.i[k as usize] as usize + 1] += 1;
            self.start[nl.j[k as usize] as usize + 1] += 1;
        }
        for p in 0..n {
            self.start[p + 1] += self.start[p];
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.start[..n]);
        self.entry.resize(2 * touching.len(), 0);
        for (c, &k) in touching.iter().enumerate() {
            let (i, j) = (nl.i[k as usize] as usize, nl.j[k as usize] as usize);
            self.entry[self.fill[i] as usize] = 2 * c as u32;
            self.fill[i] += 1;
            self.entry[self.fill[j] as usize] = 2 * c as u32 + 1;
            self.fill[j] += 1;
        }
    }
}
