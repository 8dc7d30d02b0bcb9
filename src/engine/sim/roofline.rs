//! The roofline of the pair passes: each pass as the step runs it, beside its memory half
//! (only the loads it makes, every value kept) and its arithmetic half (only the work on
//! values already in lanes), each measured on this core, over this state's own pairs.
//! A pass that costs about the larger half is at its bound; one that costs about the sum
//! does not overlap its loads with its arithmetic; one that costs more than the sum pays
//! for something neither half has (the visiting, the tail, the dispatch).

use std::marker::PhantomData;
use std::time::Instant;

use super::{Precision, Simulation};
use crate::engine::kernel::filter::FilterFloors;
use crate::engine::kernel::force::ForceFloors;
use crate::engine::kernel::parts::PairParts;
use crate::engine::kernel::{self, PairView};
use crate::engine::real::Real;
use crate::engine::simd::with_lanes;
use crate::error::{Error, Result};

/// One pass's time and its two halves, µs per call (medians over the rounds).
#[derive(Clone, Debug, serde::Serialize)]
pub struct PassFloors {
    /// Pairs the pass goes over: the live neighbour pairs (filter), the touching pairs
    /// (force).
    pub pairs: usize,
    /// Full blocks of lanes the halves time (the pass also runs the tail through `f64`).
    pub blocks: usize,
    /// Values loaded per block by scattered access: 8 records of (x, y, z, r) per side
    /// (both passes), and in the force pass one gather of `lanes` values per further
    /// input column the parts read.
    pub scattered_loads_per_block: usize,
    /// Filling the records the pass reads (once a step, before it; O(particles)): the
    /// filter's (x, y, z, r), the force pass's (v, m) and (ω, 0).
    pub records_us: f64,
    /// The pass as the step runs it, after its records.
    pub pass_us: f64,
    /// Only its scattered loads.
    pub memory_us: f64,
    /// Only its arithmetic (and its stores).
    pub arithmetic_us: f64,
    /// Both halves in one loop, each block's loads beside the arithmetic on another
    /// block's values (independent, so the core may overlap them): what the core
    /// sustains doing the pass's two kinds of work at once, the pass's measured bound.
    pub together_us: f64,
}

impl PassFloors {
    /// The pass's time over its larger half: 1 at the roofline.
    pub fn over_bound(&self) -> f64 {
        self.pass_us / self.memory_us.max(self.arithmetic_us)
    }

    /// The pass's time over the sum of its halves: 1 when nothing overlaps.
    pub fn over_sum(&self) -> f64 {
        self.pass_us / (self.memory_us + self.arithmetic_us)
    }

    /// The pass's time over its halves run together ([`Self::together_us`]): 1 when the
    /// pass is at what the core sustains for its work.
    pub fn over_together(&self) -> f64 {
        self.pass_us / self.together_us
    }
}

/// [`Simulation::roofline`]'s result.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Roofline {
    pub particles: usize,
    /// The lanes of a block.
    pub lanes: usize,
    /// The SIMD code the kernels ran (`scalar` for the reference).
    pub simd_path: String,
    pub rounds: usize,
    pub filter: PassFloors,
    pub force: PassFloors,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

impl Simulation {
    /// The roofline of the filter and the force pass on this state, on one thread:
    /// `rounds` rounds, each timing the pass and its two halves once in turn (so a change
    /// of the machine's speed falls on all three alike), medians reported. Runs on a copy:
    /// the simulation is left as it was. The law in `f64` only.
    pub fn roofline(&self, rounds: usize) -> Result<Roofline> {
        if self.config.precision != Precision::F64 {
            return Err(Error::invalid(
                "time.precision",
                self.config.precision.name(),
                "f64 (the roofline times the f64 law)",
            ));
        }
        if rounds == 0 {
            return Err(Error::invalid("rounds", "0", "at least 1"));
        }
        let mut s = self.clone();
        s.config.parallel_min = usize::MAX;
        s.stage_timing = false;
        with_lanes!(s.config.simd, s.simd_path, L => {
            let parts = s.pair_switches();
            crate::with_pair_parts!(parts, P => s.roofline_with::<L, P>(rounds))
        })
    }

    fn roofline_with<L: Real, P: PairParts>(&mut self, rounds: usize) -> Result<Roofline> {
        // One force pass of the state as it is: the touching pairs, where each finds its
        // history, and the law's scratch, as the step's next pass has them.
        self.pair_forces::<L, P>();
        let Simulation {
            particles,
            nlist,
            hist_prev,
            touching,
            filter_rec,
            motion_rec,
            spin_rec,
            hist_src,
            pair_out,
            table,
            domain,
            config,
            simd_path,
            ..
        } = self;
        let (h, c) = (&particles.hot, &particles.cold);
        let (vel, omega) = super::pairs::law_velocities(h, config);
        let filter_rec = &*filter_rec;
        let view = PairView {
            rec: filter_rec,
            motion: motion_rec,
            spin: spin_rec,
            material: &c.material,
            table,
            domain: *domain,
            dt: config.dt,
            parallel_min: usize::MAX,
        };
        // The distance test's inputs, contiguous: the first pairs' records, i then j.
        let w = L::WIDTH;
        let live = nlist.live();
        let cached = live.min(4096) / w * w;
        let cols: [Vec<f64>; 8] = std::array::from_fn(|k| {
            let (side, comp) = (k / 4, k % 4);
            (0..cached)
                .map(|q| {
                    let p = if side == 0 { nlist.i[q] } else { nlist.j[q] };
                    filter_rec[p as usize][comp]
                })
                .collect()
        });
        let (mut filtered, mut rec) = (Vec::new(), Vec::new());
        let (mut mrec, mut srec) = (Vec::new(), Vec::new());
        let (mut fp, mut fm, mut fa, mut fb) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let (mut pp, mut pm, mut pa, mut pb) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut keep = 0.0;
        let (mut fr, mut pr) = (Vec::new(), Vec::new());
        for _ in 0..rounds {
            // The records each pass reads, filled once a step before it (timed apart).
            let t = Instant::now();
            kernel::fill_records(&h.pos, &c.radius, usize::MAX, &mut rec);
            fr.push(t.elapsed().as_secs_f64());
            let t = Instant::now();
            kernel::filter_records::<L>(nlist, &rec, domain, usize::MAX, &mut filtered);
            fp.push(t.elapsed().as_secs_f64());
            let (m, a, b, k) = L::launch(FilterFloors {
                nl: nlist,
                rec: filter_rec,
                dom: domain,
                cols: &cols,
            });
            fm.push(m);
            fa.push(a);
            fb.push(b);
            keep += k;
            let t = Instant::now();
            let spins = P::ROTATION.then_some(omega);
            kernel::fill_motion_records(vel, spins, &c.mass, usize::MAX, &mut mrec, &mut srec);
            pr.push(t.elapsed().as_secs_f64());
            let t = Instant::now();
            kernel::forces::<L, P, false>(
                &view,
                nlist,
                &hist_prev.states,
                hist_src,
                touching,
                pair_out,
            );
            pp.push(t.elapsed().as_secs_f64());
            let (m, a, b, k) = L::launch(ForceFloors::<P> {
                v: &view,
                nl: nlist,
                hist: &hist_prev.states,
                src: hist_src,
                touching,
                parts: PhantomData,
            });
            pm.push(m);
            pa.push(a);
            pb.push(b);
            keep += k;
        }
        std::hint::black_box(keep);
        assert_eq!(
            &filtered, touching,
            "the filter finds the pass's touching pairs"
        );
        let us = |v: Vec<f64>| 1e6 * median(v);
        // Values per block: the records (x, y, z, r) and (v, m) of both particles, their
        // spins with rotation (records of (ω, 0)), the shear state with friction, the dashpot
        // forces where the parts keep them.
        let gathers = 16
            + if P::ROTATION { 6 } else { 0 }
            + if P::FRICTION { 4 } else { 0 }
            + if P::DAMPING_HISTORY { 3 } else { 0 };
        Ok(Roofline {
            particles: particles.len(),
            lanes: w,
            simd_path: if config.simd {
                simd_path.name().into()
            } else {
                "scalar".into()
            },
            rounds,
            filter: PassFloors {
                pairs: live,
                blocks: live / w,
                scattered_loads_per_block: 2 * 4 * w,
                records_us: us(fr),
                pass_us: us(fp),
                memory_us: us(fm),
                arithmetic_us: us(fa),
                together_us: us(fb),
            },
            force: PassFloors {
                pairs: touching.len(),
                blocks: touching.len() / w,
                scattered_loads_per_block: gathers * w,
                records_us: us(pr),
                pass_us: us(pp),
                memory_us: us(pm),
                arithmetic_us: us(pa),
                together_us: us(pb),
            },
        })
    }
}
