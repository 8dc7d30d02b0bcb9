//! Pass 1 of the pair loop: the neighbour pairs that touch now.

use rayon::prelude::*;

use super::CHUNK;
use crate::engine::domain::Domain;
use crate::engine::neighbor::within::{select_within, Records};
use crate::engine::neighbor::NeighborList;
use crate::engine::real::Real;
use crate::engine::simd::Kernel;
use crate::engine::store::Vec3Cols;

/// The filter over pairs `start..end` of the list: the inner loop each task launches.
struct Touching<'a> {
    nl: &'a NeighborList,
    rec: &'a [[f64; 4]],
    dom: &'a Domain,
    span: (usize, usize),
    out: &'a mut Vec<u32>,
}

impl Kernel for Touching<'_> {
    type Out = ();
    #[inline(always)]
    fn run<L: Real>(self) {
        let Touching {
            nl,
            span: (start, end),
            out,
            ..
        } = self;
        let (gi, gj) = (&nl.i[start..end], &nl.j[start..end]);
        select_within::<L, _>(&Records(self.rec), self.dom, 0.0, gi, gj, |q| {
            out.push((start + q) as u32)
        });
    }
}

/// Indices (ascending) of the neighbour pairs whose spheres overlap now, tested in blocks
/// of `L::WIDTH` lanes; in parallel chunks concatenated in order from `parallel_min`
/// pairs. Only the list's live pairs are tested ([`NeighborList::live`]: the others are
/// provably apart). The list is the same on every path.
pub fn filter<L: Real>(
    nl: &NeighborList,
    pos: &Vec3Cols,
    radius: &[f64],
    dom: &Domain,
    parallel_min: usize,
    out: &mut Vec<u32>,
) {
    filter_with::<L>(nl, pos, radius, dom, parallel_min, &mut Vec::new(), out)
}

/// [`filter`] with its scratch: `rec` becomes each particle's (x, y, z, r) as one record,
/// so a block of pairs loads 8 records and transposes them (on the AVX paths) instead of
/// gathering four columns per side ([`Real::gather4`]; the same values, the same bits).
pub fn filter_with<L: Real>(
    nl: &NeighborList,
    pos: &Vec3Cols,
    radius: &[f64],
    dom: &Domain,
    parallel_min: usize,
    rec: &mut Vec<[f64; 4]>,
    out: &mut Vec<u32>,
) {
    let np = radius.len();
    rec.resize(np, [0.0; 4]);
    let fill = |k0: usize, part: &mut [[f64; 4]]| {
        for (k, r) in (k0..).zip(part.iter_mut()) {
            *r = [pos.x[k], pos.y[k], pos.z[k], radius[k]];
        }
    };
    if np < parallel_min {
        fill(0, rec);
    } else {
        rec.par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, part)| fill(c * CHUNK, part));
    }
    let rec = &rec[..];
    let range = |start: usize, end: usize, out: &mut Vec<u32>| {
        L::launch(Touching {
            nl,
            rec,
            dom,
            span: (start, end),
            out,
        })
    };
    let n = nl.live();
    out.clear();
    if n < parallel_min {
        range(0, n, out);
    } else {
        let parts: Vec<Vec<u32>> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut v = Vec::new();
                range(c * CHUNK, ((c + 1) * CHUNK).min(n), &mut v);
                v
            })
            .collect();
        for p in parts {
            out.extend_from_slice(&p);
        }
    }
}
