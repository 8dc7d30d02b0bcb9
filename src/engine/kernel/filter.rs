//! Pass 1 of the pair loop: the neighbour pairs that touch now.

use rayon::prelude::*;

use super::CHUNK;
use crate::engine::domain::Domain;
use crate::engine::neighbor::within::select_within;
use crate::engine::neighbor::NeighborList;
use crate::engine::real::Real;
use crate::engine::simd::Kernel;
use crate::engine::store::Vec3Cols;

/// The filter over pairs `start..end` of the list: the inner loop each task launches.
struct Touching<'a> {
    nl: &'a NeighborList,
    pos: &'a Vec3Cols,
    radius: &'a [f64],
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
        select_within::<L>(self.pos, self.radius, self.dom, 0.0, gi, gj, |q| {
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
    let range = |start: usize, end: usize, out: &mut Vec<u32>| {
        L::launch(Touching {
            nl,
            pos,
            radius,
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
