//! Pass 3 of the pair loop (see [`super`]): the touching pairs' forces and torques
//! added to their particles, with one floating-point order whatever the thread count.
//!
//! The reference is the serial scatter: zero every particle, then for each touching pair
//! in pair order add +F to i and −F to j. The parallel form splits the particles into
//! contiguous index ranges, one task each; every task walks all touching pairs in pair
//! order and applies only the contributions to its own particles. Each particle thus
//! receives the same additions in the same order as in the serial scatter — the same bits
//! for any number of ranges — and is written by one task. The walk costs a comparison per
//! pair and range; the loads and stores of forces happen once.

use rayon::prelude::*;

use super::{lane3, PairForces};
use crate::engine::store::Vec3Cols;

/// Set `force` (and `torque` when `TORQUE`, else zero it) to the sum of the touching
/// pairs' contributions (the force pass's `out`).
/// Serially below `parallel_min` particles or on one thread, else over particle ranges
/// in parallel; the result is bitwise the same.
pub fn scatter<const TORQUE: bool>(
    out: &PairForces,
    force: &mut Vec3Cols,
    torque: &mut Vec3Cols,
    parallel_min: usize,
) {
    let n = force.len();
    let tasks = if n < parallel_min {
        1
    } else {
        // Two ranges per thread, so a slow range does not idle the other thread.
        2 * rayon::current_num_threads()
    };
    if tasks == 1 || rayon::current_num_threads() == 1 {
        let cols = (force.cols_mut(), torque.cols_mut());
        scatter_range::<TORQUE>(out, 0, cols);
        return;
    }
    let per = n.div_ceil(tasks);
    let [mut fx, mut fy, mut fz] = force.cols_mut();
    let [mut tx, mut ty, mut tz] = torque.cols_mut();
    let mut ranges = Vec::with_capacity(tasks);
    let mut lo = 0;
    while lo < n {
        let m = per.min(n - lo);
        let (a, b) = fx.split_at_mut(m);
        let (c, d) = fy.split_at_mut(m);
        let (e, f) = fz.split_at_mut(m);
        let (g, h) = tx.split_at_mut(m);
        let (i, j) = ty.split_at_mut(m);
        let (k, l) = tz.split_at_mut(m);
        ranges.push((lo, ([a, c, e], [g, i, k])));
        (fx, fy, fz, tx, ty, tz) = (b, d, f, h, j, l);
        lo += m;
    }
    ranges
        .into_par_iter()
        .for_each(|(lo, cols)| scatter_range::<TORQUE>(out, lo, cols));
}

/// The serial scatter restricted to particles `lo..lo + cols.0[0].len()`, whose force
/// and torque columns `cols` are (indexed from `lo`).
fn scatter_range<const TORQUE: bool>(
    out: &PairForces,
    lo: usize,
    cols: ([&mut [f64]; 3], [&mut [f64]; 3]),
) {
    let (mut f, mut t) = cols;
    let len = f[0].len();
    for col in f.iter_mut().chain(t.iter_mut()) {
        col.fill(0.0);
    }
    let add = |cols: &mut [&mut [f64]; 3], p: usize, v: [f64; 3]| {
        for d in 0..3 {
            cols[d][p] += v[d];
        }
    };
    for (c, &[i, j]) in out.ends.iter().enumerate() {
        let (i, j) = (i as usize, j as usize);
        let (own_i, own_j) = (i.wrapping_sub(lo) < len, j.wrapping_sub(lo) < len);
        if !(own_i || own_j) {
            continue;
        }
        let (o, l) = out.at(c);
        let fc = lane3(&o.force, l);
        if own_i {
            add(&mut f, i - lo, fc);
            if TORQUE {
                add(&mut t, i - lo, lane3(&o.torque_i, l));
            }
        }
        if own_j {
            add(&mut f, j - lo, fc.map(|x| -x));
            if TORQUE {
                add(&mut t, j - lo, lane3(&o.torque_j, l));
            }
        }
    }
}

/// The roofline's floor of the scatter: the same zeroing and the same additions to the
/// same particles in the same order, each adding a constant instead of a lane of the force
/// pass's output (the particle side alone; the columns are left holding counts, so run it
/// on a copy). Serial, as one thread runs the scatter.
pub fn scatter_traffic<const TORQUE: bool>(
    out: &PairForces,
    force: &mut Vec3Cols,
    torque: &mut Vec3Cols,
) {
    let (mut f, mut t) = (force.cols_mut(), torque.cols_mut());
    for col in f.iter_mut().chain(t.iter_mut()) {
        col.fill(0.0);
    }
    let add = |cols: &mut [&mut [f64]; 3], p: usize, v: f64| {
        for col in cols.iter_mut() {
            col[p] += v;
        }
    };
    for &[i, j] in &out.ends {
        let (i, j) = (i as usize, j as usize);
        add(&mut f, i, 1.0);
        add(&mut f, j, -1.0);
        if TORQUE {
            add(&mut t, i, 1.0);
            add(&mut t, j, 1.0);
        }
    }
}
