//! The roofline of the pair passes: each pass as the step runs it, beside its memory half
//! (only the loads it makes, every value kept) and its arithmetic half (only the work on
//! values already in lanes), each measured on this core, over this state's own pairs.
//! A pass that costs about the larger half is at its bound; one that costs about the sum
//! does not overlap its loads with its arithmetic; one that costs more than the sum pays
//! for something neither half has (the visiting, the tail, the dispatch).
//!
//! Beside them, the rest of a one-thread step that is not the neighbour list: the
//! integration (a stream over the particle columns) beside the same loads and stores with
//! the arithmetic taken out; the kinematic power (a sum in a fixed order) beside its loads
//! and products alone and its chain of subtractions alone; the scatter beside its
//! particle side alone (the same additions of constants), and the bookkeeping that runs
//! with it (the history's columns, the ledger's sums).

use std::marker::PhantomData;
use std::time::Instant;

use super::{Precision, Simulation};
use crate::engine::integrator;
use crate::engine::kernel::filter::FilterFloors;
use crate::engine::kernel::force::ForceFloors;
use crate::engine::kernel::parts::PairParts;
use crate::engine::kernel::scatter::{scatter, scatter_traffic};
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

/// The integration, kick–drift and kick, µs per step (medians over the rounds).
#[derive(Clone, Debug, serde::Serialize)]
pub struct StreamFloors {
    /// f64 values read and written per particle (a read-modify-write counts both ways).
    pub reads_per_particle: usize,
    pub writes_per_particle: usize,
    /// The two passes as the step runs them.
    pub pass_us: f64,
    /// The same loads and stores over the same columns, an add for each product.
    pub memory_us: f64,
}

impl StreamFloors {
    /// The pass over its loads and stores alone: 1 when it is bound by its traffic.
    pub fn over_memory(&self) -> f64 {
        self.pass_us / self.memory_us
    }

    /// The bytes the pass moves per second, for `particles` particles (GB/s).
    pub fn gb_per_s(&self, particles: usize) -> f64 {
        let bytes = 8 * (self.reads_per_particle + self.writes_per_particle) * particles;
        1e-3 * bytes as f64 / self.pass_us
    }
}

/// The kinematic power, −Σ (F·v + T·ω) over the kinematic particles in list order, µs per
/// call (the ledger's step calls it twice).
#[derive(Clone, Debug, serde::Serialize)]
pub struct ChainFloors {
    /// Kinematic particles summed over.
    pub particles: usize,
    /// The sum as the step runs it.
    pub pass_us: f64,
    /// Only the loads and products: the terms summed eight ways, so no subtraction waits
    /// on the last.
    pub loads_us: f64,
    /// Only the running sum: two dependent subtractions per particle, on terms read from
    /// one contiguous array.
    pub chain_us: f64,
}

impl ChainFloors {
    /// The sum over its larger half: 1 when the core overlaps the loads with the chain.
    pub fn over_bound(&self) -> f64 {
        self.pass_us / self.loads_us.max(self.chain_us)
    }
}

/// The scatter stage on one thread, µs per step.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ScatterFloors {
    /// Touching pairs scattered.
    pub contacts: usize,
    /// The forces and torques added to their particles, as the step runs it.
    pub pass_us: f64,
    /// Its particle side alone: the same zeroing and additions, of constants.
    pub particle_side_us: f64,
    /// What the stage runs beside the scatter: the pass's histories into columns, the
    /// touching pairs kept, the ledger's per-contact sums.
    pub bookkeeping_us: f64,
}

impl ScatterFloors {
    /// The scatter over its particle side: what reading the pass's lanes adds.
    pub fn over_particle_side(&self) -> f64 {
        self.pass_us / self.particle_side_us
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
    pub integration: StreamFloors,
    pub kinematic_power: ChainFloors,
    pub scatter: ScatterFloors,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

impl Simulation {
    /// The roofline of the filter and the force pass on this state, on one thread, and
    /// of the integration, the kinematic power and the scatter: `rounds` rounds, each
    /// timing every pass and its floors once in turn (so a change of the machine's speed
    /// falls on all alike), medians reported. Runs on a copy: the simulation is left as it
    /// was. The law in `f64` only.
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
            kinematic,
            stats,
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
        // The integration and its floor on a copy of the particles (both move them), the
        // scatter and its floor into copies of the force columns.
        let mut moved = particles.clone();
        let (rotation, predict, dt) = (config.rotation, config.predict_velocity, config.dt);
        let (mut force, mut torque) = (h.force.clone(), h.torque.clone());
        // The pass's histories kept into a copy, as the step keeps them.
        let (mut terms, mut kept) = (Vec::new(), hist_prev.clone());
        let (mut ip, mut im) = (Vec::new(), Vec::new());
        let (mut wp, mut wl, mut wc) = (Vec::new(), Vec::new(), Vec::new());
        let (mut sp, mut ss, mut sb) = (Vec::new(), Vec::new(), Vec::new());
        for round in 0..rounds {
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
            // The pass and its floor in turn first (the one run second finds the columns
            // in the cache when they fit in L3 but not in L2).
            let mut integration = |floor: bool| {
                let t = Instant::now();
                if floor {
                    integrator::floors::integration_traffic(&mut moved, rotation, predict);
                    im.push(t.elapsed().as_secs_f64());
                } else {
                    integrator::kick_drift(&mut moved, dt, rotation, predict, false);
                    integrator::half_kick(&mut moved, dt, rotation, false);
                    ip.push(t.elapsed().as_secs_f64());
                }
            };
            let odd = round % 2 == 1;
            integration(odd);
            integration(!odd);
            let t = Instant::now();
            keep += integrator::kinematic_power(particles, kinematic, false);
            wp.push(t.elapsed().as_secs_f64());
            let t = Instant::now();
            keep += integrator::floors::power_loads(particles, kinematic);
            wl.push(t.elapsed().as_secs_f64());
            integrator::floors::power_terms(particles, kinematic, &mut terms);
            let t = Instant::now();
            keep += integrator::floors::power_chain(&terms);
            wc.push(t.elapsed().as_secs_f64());
            // The scatter compiled as the step has it, and its floor, in turn first as the
            // integration's.
            let torques = super::pairs::scatters_torques::<P>();
            let mut scattered = |floor: bool| {
                let t = Instant::now();
                match (floor, torques) {
                    (false, true) => scatter::<true>(pair_out, &mut force, &mut torque, usize::MAX),
                    (false, false) => {
                        scatter::<false>(pair_out, &mut force, &mut torque, usize::MAX)
                    }
                    (true, true) => scatter_traffic::<true>(pair_out, &mut force, &mut torque),
                    (true, false) => scatter_traffic::<false>(pair_out, &mut force, &mut torque),
                }
                let e = t.elapsed().as_secs_f64();
                if floor {
                    ss.push(e)
                } else {
                    sp.push(e)
                }
                force.x().first().copied().unwrap_or(0.0)
            };
            keep += scattered(odd) + scattered(!odd);
            let t = Instant::now();
            super::pairs::keep_pass::<P>(pair_out, touching, &mut kept, stats);
            sb.push(t.elapsed().as_secs_f64());
        }
        std::hint::black_box((keep, &moved, &kept, &*stats));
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
            integration: {
                let (r, w) = integrator::floors::values_moved(rotation, predict);
                StreamFloors {
                    reads_per_particle: r,
                    writes_per_particle: w,
                    pass_us: us(ip),
                    memory_us: us(im),
                }
            },
            kinematic_power: ChainFloors {
                particles: kinematic.len(),
                pass_us: us(wp),
                loads_us: us(wl),
                chain_us: us(wc),
            },
            scatter: ScatterFloors {
                contacts: pair_out.len(),
                pass_us: us(sp),
                particle_side_us: us(ss),
                bookkeeping_us: us(sb),
            },
        })
    }
}
