//! Building the list: particles binned into the cell grid by a counting sort, then every
//! cell's candidates (its own particles and those of its 13 forward neighbours) tested in
//! blocks of lanes with [`select_within`].

use rayon::prelude::*;

use super::grid::{interaction_range, largest_radius, Grid, BUILD_CHUNK};
use super::within::{select_within, Columns};
use super::NeighborList;
use crate::engine::domain::Domain;
use crate::engine::real::{dot, Real};
use crate::engine::simd::Kernel;
use crate::engine::store::{Kind, Vec3Cols};
use crate::error::Result;

/// Candidates buffered before they are tested in lanes.
const FLUSH_AT: usize = 1024;

/// Particle indices sorted by cell: cell `c` holds `members[start[c]..start[c + 1]]`, in
/// ascending index order (a counting sort, so the order is the same on any thread count).
struct Bins {
    start: Vec<usize>,
    members: Vec<usize>,
    /// Per particle: its cell's x and its row `y + ny z` (what [`Rows`] keeps, taken
    /// from the cell's coordinates rather than divided out of the linear index).
    xrow: Vec<(u32, u32)>,
    /// Every coordinate is in [lo, hi) on the periodic axes.
    wrapped: bool,
}

impl Bins {
    fn new(grid: &Grid, pos: &Vec3Cols, domain: &Domain, par: bool) -> Self {
        let np = pos.len();
        let ny = grid.n[1];
        let of = grid.cells_of(pos, domain, par);
        let cell_of = |c: &[u32; 3]| {
            let c = c.map(|c| c as usize);
            (grid.linear(c), (c[0] as u32, (c[1] + ny * c[2]) as u32))
        };
        let (cells, xrow): (Vec<usize>, Vec<(u32, u32)>) = if par {
            of.par_iter().map(cell_of).unzip()
        } else {
            of.iter().map(cell_of).unzip()
        };
        let ncell = grid.cells();
        let mut start = vec![0usize; ncell + 1];
        for &c in &cells {
            start[c + 1] += 1;
        }
        for c in 0..ncell {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut members = vec![0usize; np];
        for (i, &c) in cells.iter().enumerate() {
            members[fill[c]] = i;
            fill[c] += 1;
        }
        let wrapped = (0..3).all(|k| {
            !domain.periodic[k]
                || pos.cols()[k]
                    .iter()
                    .all(|&x| x >= domain.lo[k] && x < domain.hi[k])
        });
        Self {
            start,
            members,
            xrow,
            wrapped,
        }
    }

    fn cell(&self, c: usize) -> &[usize] {
        &self.members[self.start[c]..self.start[c + 1]]
    }
}

/// The kinematic particles as a bitset, so a block of consecutive particles reads its
/// kinds as one word.
struct KinematicBits(Vec<u64>);

impl KinematicBits {
    fn new(kind: &[Kind]) -> Self {
        let mut w = vec![0u64; kind.len() / 64 + 2];
        for (i, k) in kind.iter().enumerate() {
            if *k == Kind::Kinematic {
                w[i / 64] |= 1 << (i % 64);
            }
        }
        Self(w)
    }

    #[inline(always)]
    fn get(&self, i: usize) -> bool {
        self.0[i / 64] >> (i % 64) & 1 == 1
    }

    /// Bit `l` set where particle `at + l` is kinematic, for `l < 32`.
    #[inline(always)]
    fn block(&self, at: usize) -> u32 {
        let (w, o) = (at / 64, at % 64);
        let lo = self.0[w] >> o;
        let hi = if o == 0 { 0 } else { self.0[w + 1] << (64 - o) };
        (lo | hi) as u32
    }
}

/// The 13 forward neighbours of a cell (offsets after (0, 0, 0) in z, y, x order), with
/// per-axis tables of the wrapped coordinate at offset −1, 0, +1 (`None` off an open
/// edge), so no division or remainder is needed per neighbour cell.
struct HalfStencil {
    forward: Vec<[i64; 3]>,
    steps: [Vec<[Option<usize>; 3]>; 3],
}

impl HalfStencil {
    fn new(grid: &Grid, domain: &Domain) -> Self {
        let forward = (-1i64..=1)
            .flat_map(|dz| (-1i64..=1).flat_map(move |dy| (-1i64..=1).map(move |dx| [dx, dy, dz])))
            .filter(|o| (o[2], o[1], o[0]) > (0, 0, 0))
            .collect();
        let steps = std::array::from_fn(|k| {
            let nk = grid.n[k] as i64;
            (0..nk)
                .map(|c| {
                    std::array::from_fn(|d| {
                        let v = c + d as i64 - 1;
                        if domain.periodic[k] {
                            Some(v.rem_euclid(nk) as usize)
                        } else {
                            (0..nk).contains(&v).then_some(v as usize)
                        }
                    })
                })
                .collect()
        });
        Self { forward, steps }
    }

    fn neighbour(&self, grid: &Grid, cc: [usize; 3], o: [i64; 3]) -> Option<usize> {
        let x = self.steps[0][cc[0]][(o[0] + 1) as usize]?;
        let y = self.steps[1][cc[1]][(o[1] + 1) as usize]?;
        let z = self.steps[2][cc[2]][(o[2] + 1) as usize]?;
        Some(grid.linear([x, y, z]))
    }
}

/// The particle order the reorder leaves ([`super::morton_order`]): by row of cells
/// (a row is the cells of one (y, z), rows in Morton order of (y, z)), then by x, then by
/// index. Each cell's particles are then one index range, and so are the cells of a row
/// between two x: the half stencil of a particle is at most ten runs of consecutive
/// particles, which the lanes load directly.
struct Rows {
    /// Cells along x; periodic along x.
    nx: usize,
    periodic_x: bool,
    /// Per linear cell (`x + nx * row`): its first particle, and one past its last.
    first: Vec<u32>,
    end: Vec<u32>,
    /// Per particle: its cell's x and its row (`y + ny * z`).
    at: Vec<(u32, u32)>,
    /// Per row: the rows (y + 1, z), (y − 1, z + 1), (y, z + 1), (y + 1, z + 1), where they
    /// exist (`u32::MAX` off an open edge), each with the periodic image shift (y, z) of
    /// its particles relative to the row's (±L across a periodic edge, else 0).
    forward: Vec<[(u32, [f64; 2]); 4]>,
    /// The box length along x: the image shift of a run across the periodic x edge.
    len_x: f64,
}

/// A run of consecutive particles `s..e` of a particle's half stencil, and the image
/// shift that takes their separation from the particle to its minimum image.
type Run = (usize, usize, [f64; 3]);

impl Rows {
    /// `None` unless the particles are in row order.
    fn new(grid: &Grid, bins: &mut Bins, domain: &Domain) -> Option<Self> {
        // The image shifts assume the coordinates are in [lo, hi) on the periodic axes
        // (the rebuild wraps them before the reorder).
        if !bins.wrapped {
            return None;
        }
        let (nx, ny, nz) = (grid.n[0], grid.n[1], grid.n[2]);
        let mut order: Vec<(u64, usize, usize)> = (0..nz)
            .flat_map(|z| {
                (0..ny).map(move |y| (super::morton::encode(y as u32, z as u32, 0), y, z))
            })
            .collect();
        order.sort_unstable();
        let ncell = grid.cells();
        let mut first = vec![0u32; ncell];
        let mut end = vec![0u32; ncell];
        let mut next = 0u32;
        for &(_, y, z) in &order {
            for x in 0..nx {
                let c = grid.linear([x, y, z]);
                let m = bins.cell(c);
                if m.iter().enumerate().any(|(k, &i)| i != next as usize + k) {
                    return None;
                }
                first[c] = next;
                next += m.len() as u32;
                end[c] = next;
            }
        }
        let at = std::mem::take(&mut bins.xrow);
        // The neighbouring cell coordinate along axis k, and the image shift of its
        // particles: a particle of cell v sees one of cell v + d across the upper edge at
        // separation ≈ +L (its minimum image subtracts L), across the lower edge at ≈ −L.
        let step = |v: usize, k: usize, d: i64| -> Option<(usize, f64)> {
            let (w, nk) = (v as i64 + d, grid.n[k] as i64);
            if domain.periodic[k] {
                let shift = if w >= nk {
                    domain.length(k)
                } else if w < 0 {
                    -domain.length(k)
                } else {
                    0.0
                };
                Some((w.rem_euclid(nk) as usize, shift))
            } else {
                (0..nk).contains(&w).then_some((w as usize, 0.0))
            }
        };
        let forward = (0..ny * nz)
            .map(|row| {
                let (y, z) = (row % ny, row / ny);
                [(1, 0), (-1, 1), (0, 1), (1, 1)].map(|(dy, dz)| {
                    match (step(y, 1, dy), step(z, 2, dz)) {
                        (Some((yy, sy)), Some((zz, sz))) => ((yy + ny * zz) as u32, [sy, sz]),
                        _ => (u32::MAX, [0.0; 2]),
                    }
                })
            })
            .collect();
        Some(Self {
            nx,
            periodic_x: domain.periodic[0],
            first,
            end,
            at,
            forward,
            len_x: domain.length(0),
        })
    }

    /// The particles of cells `x0..=x1` of `row`.
    #[inline(always)]
    fn span(&self, row: usize, x0: usize, x1: usize) -> (usize, usize) {
        let base = row * self.nx;
        (self.first[base + x0] as usize, self.end[base + x1] as usize)
    }

    /// The half stencil of the particles of cell `(x, row)`, in a fixed order: the run
    /// of its own cell from a particle `i` on is `i + 1 .. own_end` (returned), and the
    /// runs every particle of the cell shares follow it, into `out` (their count
    /// returned). The half stencil: the rest of the own cell and the cell at x + 1, then
    /// the cells x − 1 ..= x + 1 of the rows (y + 1, z), (y − 1, z + 1), (y, z + 1),
    /// (y + 1, z + 1): every pair once, as the 13 forward neighbours of a cell give it.
    /// Across a periodic x edge a row's cells are two runs. Each run carries the image
    /// shift of its cells (see [`Search::scan`]); empty runs are left out.
    #[inline(always)]
    fn cell_runs(&self, (x, row): (u32, u32), out: &mut [Run; 10]) -> (usize, usize) {
        let (x, row) = (x as usize, row as usize);
        let nx = self.nx;
        let lx = self.len_x;
        let mut n = 0;
        let mut push = |r: (usize, usize), s: [f64; 3]| {
            out[n] = (r.0, r.1, s);
            n += usize::from(r.0 < r.1);
        };
        // Own row: the own cell and the cell at x + 1 (one run from i + 1 on), or across
        // the periodic x edge the own cell, then cell 0 in its image.
        let own_end = if x + 1 < nx {
            self.span(row, x, x + 1).1
        } else {
            if self.periodic_x {
                push(self.span(row, 0, 0), [lx, 0.0, 0.0]);
            }
            self.span(row, x, x).1
        };
        for &(r, [sy, sz]) in &self.forward[row] {
            if r == u32::MAX {
                continue;
            }
            let r = r as usize;
            if !self.periodic_x {
                push(
                    self.span(r, x.saturating_sub(1), (x + 1).min(nx - 1)),
                    [0.0, sy, sz],
                );
            } else if x == 0 {
                push(self.span(r, nx - 1, nx - 1), [-lx, sy, sz]);
                push(self.span(r, 0, 1), [0.0, sy, sz]);
            } else if x == nx - 1 {
                push(self.span(r, nx - 2, nx - 1), [0.0, sy, sz]);
                push(self.span(r, 0, 0), [lx, sy, sz]);
            } else {
                push(self.span(r, x - 1, x + 1), [0.0, sy, sz]);
            }
        }
        (own_end, n)
    }
}

/// For each 8-bit lane mask, its set lanes in ascending order (then 0s): the compaction
/// [`Found::append`] does with one table read.
static COMPRESS8: [[u8; 8]; 256] = {
    let mut t = [[0u8; 8]; 256];
    let mut m = 0;
    while m < 256 {
        let (mut k, mut l) = (0, 0);
        while l < 8 {
            if m >> l & 1 == 1 {
                t[m][k] = l as u8;
                k += 1;
            }
            l += 1;
        }
        m += 1;
    }
    t
};

/// The pairs one part of a build found, in visiting order: `i[..n]`, `j[..n]`. The
/// columns are written a whole block of lanes at a time, every lane, and `n` advances by
/// the lanes in range only (no branch per pair); past `n` they hold scratch.
#[derive(Default)]
pub(super) struct Found {
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    pub n: usize,
}

impl Found {
    /// Append `(i, b + l)` for each lane `l < w` set in `mask`, in ascending `l`.
    #[inline(always)]
    fn append(&mut self, i: u32, b: u32, mask: u32, w: usize) {
        if self.j.len() < self.n + w {
            let grow = (2 * self.j.len()).max(self.n + w).max(1024);
            self.i.resize(grow, 0);
            self.j.resize(grow, 0);
        }
        let (oi, oj) = (
            &mut self.i[self.n..self.n + w],
            &mut self.j[self.n..self.n + w],
        );
        // One table read: the set lanes in order (every lane type is at most 8 wide).
        debug_assert!(w <= 8, "a block of at most 8 lanes");
        let lanes = &COMPRESS8[mask as usize & 0xff];
        for l in 0..w {
            oi[l] = i;
            oj[l] = b + lanes[l] as u32;
        }
        self.n += mask.count_ones() as usize;
    }

    /// The found pairs.
    pub fn pairs(&self) -> (&[u32], &[u32]) {
        (&self.i[..self.n], &self.j[..self.n])
    }
}

/// What every part of a build reads.
struct Search<'a> {
    pos: &'a Vec3Cols,
    radius: &'a [f64],
    kind: &'a [Kind],
    domain: &'a Domain,
    skin: f64,
    grid: Grid,
    bins: Bins,
    kinematic: KinematicBits,
}

/// Candidate pairs in visiting order, tested in lanes when the buffer fills.
#[derive(Default)]
struct Candidates {
    i: Vec<u32>,
    j: Vec<u32>,
}

impl Search<'_> {
    /// Buffer `(i, j)` unless both are kinematic (their relative motion is prescribed).
    #[inline]
    fn candidate(&self, i: usize, j: usize, c: &mut Candidates) {
        if self.kind[i] != Kind::Kinematic || self.kind[j] != Kind::Kinematic {
            c.i.push(i as u32);
            c.j.push(j as u32);
        }
    }

    /// Test the buffered candidates in order, appending the near ones to the list.
    #[inline(always)]
    fn flush<L: Real>(&self, c: &mut Candidates, out_i: &mut Vec<u32>, out_j: &mut Vec<u32>) {
        let (ci, cj) = (&c.i, &c.j);
        let spheres = Columns {
            pos: self.pos,
            radius: self.radius,
        };
        select_within::<L, _>(&spheres, self.domain, self.skin, ci, cj, |q| {
            out_i.push(ci[q]);
            out_j.push(cj[q]);
        });
        c.i.clear();
        c.j.clear();
    }

    /// The pairs of cells `c0..c1` (linear order, x fastest) with the half stencil: each
    /// cell with itself (j after i) and its 13 forward neighbours, so every pair is
    /// visited once without a j > i test.
    #[inline(always)]
    fn cell_range<L: Real>(
        &self,
        stencil: &HalfStencil,
        (c0, c1): (usize, usize),
        out_i: &mut Vec<u32>,
        out_j: &mut Vec<u32>,
    ) {
        let mut buf = Candidates {
            i: Vec::with_capacity(2 * FLUSH_AT),
            j: Vec::with_capacity(2 * FLUSH_AT),
        };
        for c in c0..c1 {
            let cc = self.grid.coords(c);
            let mine = self.bins.cell(c);
            for (a, &i) in mine.iter().enumerate() {
                for &j in &mine[a + 1..] {
                    self.candidate(i, j, &mut buf);
                }
            }
            for o in &stencil.forward {
                let Some(cn) = stencil.neighbour(&self.grid, cc, *o) else {
                    continue;
                };
                for &i in mine {
                    for &j in self.bins.cell(cn) {
                        self.candidate(i, j, &mut buf);
                    }
                }
            }
            if buf.i.len() >= FLUSH_AT {
                self.flush::<L>(&mut buf, out_i, out_j);
            }
        }
        self.flush::<L>(&mut buf, out_i, out_j);
    }

    /// The pairs of particles `i0..i1` when the particles are in row order (see
    /// [`Rows`]): each particle is tested against the runs of consecutive particles its
    /// half stencil covers, a block of lanes at a time, loaded directly (no index buffer,
    /// no gathers). Pairs come out by `i`, then run, then `j`.
    #[inline(always)]
    fn particle_range<L: Real>(&self, rows: &Rows, (i0, i1): (usize, usize), out: &mut Found) {
        let mut shared = [(0usize, 0usize, [0.0; 3]); 10];
        let (mut cell, mut own_end, mut n) = ((u32::MAX, u32::MAX), 0, 0);
        for i in i0..i1 {
            // The particles of a cell are consecutive: their shared runs found once.
            if rows.at[i] != cell {
                cell = rows.at[i];
                (own_end, n) = rows.cell_runs(cell, &mut shared);
            }
            if i + 1 < own_end {
                self.scan::<L, false>(i, (i + 1, own_end, [0.0; 3]), out);
            }
            for &run in &shared[..n] {
                // Most runs are in the particle's own image: nothing to subtract (x − 0 is
                // x, so both give the same bits), and fewer registers held.
                if run.2 == [0.0; 3] {
                    self.scan::<L, false>(i, run, out);
                } else {
                    self.scan::<L, true>(i, run, out);
                }
            }
        }
    }

    /// Append `(i, j)` for each `j` in `s..e`, ascending, within range of `i` (pairs of
    /// two kinematic particles left out).
    ///
    /// No minimum image per pair: the run's cells are the neighbours of `i`'s cell in
    /// one image, whose shift `shift` (0 or ±L per axis) is what the minimum image
    /// subtracts for every pair of the run that can be in range. With at least three
    /// cells along a periodic axis, a pair within range (closer than one cell width)
    /// has that one image within half a box length, where the minimum image rounds
    /// d/L to exactly the shift's multiple of L; so d − shift is the minimum image's
    /// separation bit for bit, and a pair it leaves out of range is out of range in
    /// every image. The test is then that of [`super::within::near`], the same bits.
    #[inline(always)]
    fn scan<L: Real, const SHIFT: bool>(&self, i: usize, (s, e, shift): Run, out: &mut Found) {
        let p = self.pos;
        let np = p.len();
        let w = L::WIDTH;
        let xi = [L::splat(p.x[i]), L::splat(p.y[i]), L::splat(p.z[i])];
        let sh = shift.map(L::splat);
        let ri = L::splat(self.radius[i]);
        let skin = L::splat(self.skin);
        let skip_kinematic = self.kinematic.get(i);
        let mut b = s;
        while b < e {
            let n = e - b;
            let mut mask = if b + w <= np {
                let mut d = [
                    xi[0] - L::load(&p.x, b),
                    xi[1] - L::load(&p.y, b),
                    xi[2] - L::load(&p.z, b),
                ];
                if SHIFT {
                    d = [d[0] - sh[0], d[1] - sh[1], d[2] - sh[2]];
                }
                let cut = (ri + L::load(self.radius, b)) + skin;
                let m = L::bitmask(dot(d, d).lt(cut * cut));
                if n < w {
                    m & ((1u32 << n) - 1)
                } else {
                    m
                }
            } else {
                // The last particles of the store, fewer than a block: one at a time.
                let mut m = 0u32;
                for l in 0..n.min(w) {
                    let j = b + l;
                    let d = [
                        (p.x[i] - p.x[j]) - shift[0],
                        (p.y[i] - p.y[j]) - shift[1],
                        (p.z[i] - p.z[j]) - shift[2],
                    ];
                    let cut = (self.radius[i] + self.radius[j]) + self.skin;
                    m |= u32::from(dot(d, d) < cut * cut) << l;
                }
                m
            };
            if skip_kinematic {
                mask &= !self.kinematic.block(b);
            }
            if mask != 0 {
                out.append(i as u32, b as u32, mask, w);
            }
            b += w;
        }
    }

    /// Fewer than three cells along a periodic axis: neighbours coincide, so every
    /// particle visits the distinct cells of its full stencil and keeps j > i.
    #[inline(always)]
    fn full_stencil<L: Real>(&self, out_i: &mut Vec<u32>, out_j: &mut Vec<u32>) {
        let mut stencil = Vec::with_capacity(27);
        let mut buf = Candidates::default();
        for i in 0..self.pos.len() {
            let ci = self.grid.cell_of(self.pos.get(i), self.domain);
            self.grid.stencil(ci, self.domain, &mut stencil);
            for &c in &stencil {
                for &j in self.bins.cell(c) {
                    if j > i {
                        self.candidate(i, j, &mut buf);
                    }
                }
            }
            self.flush::<L>(&mut buf, out_i, out_j);
        }
    }
}

/// How a build's work is split: particles in row order (into gap classes), cells, or
/// (a box too small for the half stencil) every particle's full stencil.
#[derive(Clone, Copy)]
enum Units<'a> {
    Rows(&'a Rows),
    Cells(&'a HalfStencil),
    Full,
}

/// Where a part of a build goes, in visiting order: the row path writes whole blocks of
/// lanes ([`Found`]), the others push pair by pair.
enum Out<'a> {
    Found(&'a mut Found),
    Flat(&'a mut Vec<u32>, &'a mut Vec<u32>),
}

/// One task's part of a build (`span` of its units), appended to `out`: the inner loop
/// each task launches (see [`Real::launch`]).
struct Part<'a, 's> {
    search: &'a Search<'s>,
    units: Units<'a>,
    span: (usize, usize),
    out: Out<'a>,
}

impl Kernel for Part<'_, '_> {
    type Out = ();
    #[inline(always)]
    fn run<L: Real>(self) {
        let s = self.search;
        match (self.units, self.out) {
            (Units::Rows(rows), Out::Found(c)) => s.particle_range::<L>(rows, self.span, c),
            (Units::Cells(stencil), Out::Flat(vi, vj)) => {
                s.cell_range::<L>(stencil, self.span, vi, vj)
            }
            (Units::Full, Out::Flat(vi, vj)) => s.full_stencil::<L>(vi, vj),
            _ => unreachable!("the row path writes blocks, the others push pairs"),
        }
    }
}

impl NeighborList {
    /// Rebuild from the current positions. Pairs of two kinematic particles are left out
    /// (their relative motion is prescribed, so they exert nothing the scene uses).
    ///
    /// Candidates are tested in blocks of `L::WIDTH` lanes (`f64`: the scalar reference).
    /// From `parallel_min` particles the particles (or cells) are split into ranges built
    /// in parallel and concatenated in order. Lanes give the scalar answers and the
    /// ranges keep the order, so the list is the same pair for pair on every path.
    pub fn build<L: Real>(
        &mut self,
        pos: &Vec3Cols,
        radius: &[f64],
        kind: &[Kind],
        domain: &Domain,
        parallel_min: usize,
    ) -> Result<()> {
        let np = pos.len();
        let par = np >= parallel_min;
        let rmax = largest_radius(radius);
        let grid = Grid::new(pos, domain, interaction_range(rmax, self.skin))?;
        let mut bins = Bins::new(&grid, pos, domain, par);
        let half_ok = (0..3).all(|k| !domain.periodic[k] || grid.n[k] >= 3);
        let rows = if half_ok {
            Rows::new(&grid, &mut bins, domain)
        } else {
            None
        };
        let search = Search {
            pos,
            radius,
            kind,
            domain,
            skin: self.skin,
            grid,
            bins,
            kinematic: KinematicBits::new(kind),
        };
        self.i.clear();
        self.j.clear();
        if let Some(rows) = &rows {
            // Particles in row order: runs loaded into lanes.
            let range = |span, c: &mut Found| {
                L::launch(Part {
                    search: &search,
                    units: Units::Rows(rows),
                    span,
                    out: Out::Found(c),
                })
            };
            if par {
                let parts: Vec<Found> = (0..np.div_ceil(BUILD_CHUNK))
                    .into_par_iter()
                    .map(|t| {
                        let mut c = Found::default();
                        range((t * BUILD_CHUNK, ((t + 1) * BUILD_CHUNK).min(np)), &mut c);
                        c
                    })
                    .collect();
                let total = parts.iter().map(|p| p.n).sum();
                self.i.reserve(total);
                self.j.reserve(total);
                for p in &parts {
                    let (pi, pj) = p.pairs();
                    self.i.extend_from_slice(pi);
                    self.j.extend_from_slice(pj);
                }
            } else {
                let mut c = Found {
                    i: std::mem::take(&mut self.i),
                    j: std::mem::take(&mut self.j),
                    n: 0,
                };
                range((0, np), &mut c);
                c.i.truncate(c.n);
                c.j.truncate(c.n);
                (self.i, self.j) = (c.i, c.j);
            }
        } else {
            if !half_ok {
                L::launch(Part {
                    search: &search,
                    units: Units::Full,
                    span: (0, np),
                    out: Out::Flat(&mut self.i, &mut self.j),
                });
            } else {
                // Cells as units (e.g. the first build, before any reorder, or with the
                // reorder off).
                let stencil = HalfStencil::new(&search.grid, domain);
                let ncell = search.grid.cells();
                let per_task = (ncell * BUILD_CHUNK).div_ceil(np.max(1)).max(1);
                let range = |span, vi: &mut Vec<u32>, vj: &mut Vec<u32>| {
                    L::launch(Part {
                        search: &search,
                        units: Units::Cells(&stencil),
                        span,
                        out: Out::Flat(vi, vj),
                    })
                };
                if par {
                    let parts: Vec<(Vec<u32>, Vec<u32>)> = (0..ncell.div_ceil(per_task))
                        .into_par_iter()
                        .map(|t| {
                            let (mut vi, mut vj) = (Vec::new(), Vec::new());
                            range(
                                (t * per_task, ((t + 1) * per_task).min(ncell)),
                                &mut vi,
                                &mut vj,
                            );
                            (vi, vj)
                        })
                        .collect();
                    let total = parts.iter().map(|p| p.0.len()).sum();
                    self.i.reserve(total);
                    self.j.reserve(total);
                    for (vi, vj) in parts {
                        self.i.extend_from_slice(&vi);
                        self.j.extend_from_slice(&vj);
                    }
                } else {
                    range((0, ncell), &mut self.i, &mut self.j);
                }
            }
        }
        self.sort_by_gap::<L>(pos, radius, domain, par);
        self.ref_pos = pos.clone();
        self.rmax = rmax;
        self.builds += 1;
        Ok(())
    }
}
