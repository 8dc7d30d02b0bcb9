//! The pair loop, in three passes, so that threads and SIMD lanes never change the
//! result:
//! 1. [`mod@filter`] — a distance test over all neighbour pairs writes the compact list of
//!    touching pairs (most candidate pairs do not touch: ≈ 6 % in the collisional seed
//!    cell);
//! 2. [`mod@force`] — the contact law (paper Eq. 1–3) for each touching pair, written to its
//!    own lane of a block of [`PairForces`]: independent per pair, so it runs in parallel
//!    chunks, a block of lanes at a time (gathered once, the law evaluated on lanes, each
//!    result field stored with one vector store);
//! 3. [`mod@scatter`] — forces and torques added to the particles with every particle's sum
//!    in pair order, so every floating-point sum has one order whatever the thread count.
//!
//! Every pass is generic over its lane type `L: Real`: `f64` is the scalar reference,
//! [`SimdReal`] the SIMD path (blocks of [`LANES`], the tail through `f64`). The law, the
//! distance test and the minimum image are written once over [`Real`], so the two paths
//! give the same bits (`tests/simd_parity.rs`); the step picks `L` once from
//! `SimConfig::simd`. Which parts of the model the law and the stores compute (friction,
//! damping, rotation, energy terms) is a type too, [`parts::PairParts`],
//! picked once per pass. Passes run on the caller's rayon pool when there is enough work;
//! the result is bitwise identical to running them serially.

pub mod filter;
pub mod force;
pub mod parts;
pub mod scatter;

pub use filter::{fill_motion_records, fill_records, filter, filter_records, filter_with};
pub use force::forces;

use parts::PairParts;

use crate::engine::contact::hertz_mindlin::ShearState;
use crate::engine::contact::material::PairTable;
use crate::engine::domain::Domain;
use crate::engine::history::HistoryCols;
use crate::engine::real::{Real, SimdReal, LANES, V3};
use crate::engine::store::Vec3Cols;

/// Work items per parallel task (a multiple of [`LANES`]).
const CHUNK: usize = 1024;

/// Everything the force pass reads. The particles come as records, 8 loads and a
/// transpose per side of a block instead of a gather per column (on this machine kind a
/// hardware gather costs several times a record's values; see docs/performance.md).
pub struct PairView<'a> {
    /// Each particle's (x, y, z, r), as the filter reads them ([`filter::fill_records`]).
    pub rec: &'a [[f64; 4]],
    /// Each particle's (vx, vy, vz, m) and, with rotation, its (ωx, ωy, ωz, 0)
    /// ([`filter::fill_motion_records`]; `spin` is not read without rotation and may be
    /// empty).
    pub motion: &'a [[f64; 4]],
    pub spin: &'a [[f64; 4]],
    pub material: &'a [u16],
    pub table: &'a PairTable,
    /// The box, held by value: the force pass reads its lengths for every block, and a
    /// copy in the view lets them stay in registers across the blocks' stores.
    pub domain: Domain,
    pub dt: f64,
    /// Below this many items a pass runs serially (rayon's fork–join costs microseconds).
    pub parallel_min: usize,
}

/// The law's result for one touching pair (`R = f64`) or a block of [`LANES`] of them
/// (`R = SimdReal`): what the scatter and the energy sums need.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairResult<R: Real> {
    pub force: V3<R>,
    pub torque_i: V3<R>,
    pub torque_j: V3<R>,
    pub history: ShearState<R>,
    pub overlap_ratio: R,
    pub elastic_energy: R,
    pub damping_power_n: R,
    pub damping_power_t: R,
    pub slip_energy: R,
    pub stiffness_energy: R,
}

/// The force pass's output: touching pair `c` is lane `c % LANES` of `blocks[c / LANES]`
/// and its particles are `ends[c]` (so the scatter need not look them up in the list
/// again). Field-major blocks, so the SIMD path writes each field with one vector store
/// and every field of a block is one 64-byte cache line: fields a step does not need
/// (torques without rotation, history without friction, energies
/// without the ledger) are never touched, and keep what an earlier pass left.
#[derive(Clone, Debug, Default)]
pub struct PairForces {
    pub blocks: Vec<PairResult<SimdReal>>,
    pub ends: Vec<[u32; 2]>,
}

impl PairForces {
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    /// The result block and lane of touching pair `c`.
    #[inline(always)]
    pub fn at(&self, c: usize) -> (&PairResult<SimdReal>, usize) {
        (&self.blocks[c / LANES], c % LANES)
    }

    /// The histories the force pass wrote, as compact columns in pair order, plus the
    /// zero entry for pairs without history (see [`crate::engine::history::PairHistory`]):
    /// the dashpot forces with the parts `P` that keep them, else none.
    pub fn collect_history<P: PairParts>(&self, cols: &mut HistoryCols) {
        let n = self.len();
        let col = |get: &dyn Fn(&PairResult<SimdReal>) -> &SimdReal, dst: &mut Vec<f64>| {
            // Whole blocks copied lane by lane (a flattening iterator costs a bounds and
            // length check per value), then cut to the pairs and padded with one 0.
            dst.clear();
            dst.reserve(self.blocks.len() * LANES + 1);
            for o in &self.blocks {
                dst.extend_from_slice(get(o).as_array());
            }
            dst.truncate(n);
            dst.push(0.0);
        };
        col(&|o| &o.history.shear[0], &mut cols.shear.x);
        col(&|o| &o.history.shear[1], &mut cols.shear.y);
        col(&|o| &o.history.shear[2], &mut cols.shear.z);
        col(&|o| &o.history.ks, &mut cols.ks);
        if P::DAMPING_HISTORY {
            col(&|o| &o.history.damping[0], &mut cols.damping.x);
            col(&|o| &o.history.damping[1], &mut cols.damping.y);
            col(&|o| &o.history.damping[2], &mut cols.damping.z);
        } else {
            cols.damping = Vec3Cols::default();
        }
    }
}

/// Lane `l` of `x`, read in place (one load; a copy of the whole vector first costs a
/// spill per read in the scatter's loops).
#[inline(always)]
pub fn lane(x: &SimdReal, l: usize) -> f64 {
    x.as_array()[l]
}

/// Lane `l` of each component of `x`, read in place.
#[inline(always)]
pub fn lane3(x: &V3<SimdReal>, l: usize) -> [f64; 3] {
    [lane(&x[0], l), lane(&x[1], l), lane(&x[2], l)]
}
