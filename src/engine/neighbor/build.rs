//! Building the list: particles binned into the cell grid by a counting sort, then every
//! cell's candidates (its own particles and those of its 13 forward neighbours) tested in
//! blocks of lanes with [`select_within`].

use rayon::prelude::*;

use super::grid::{interaction_range, Grid, BUILD_CHUNK};
use super::within::select_within;
use super::NeighborList;
use crate::engine::domain::Domain;
use crate::engine::real::Real;
use crate::engine::store::{Kind, Vec3Cols};
use crate::error::Result;

/// Candidates buffered before they are tested in lanes.
const FLUSH_AT: usize = 1024;

/// Particle indices sorted by cell: cell `c` holds `members[start[c]..start[c + 1]]`, in
/// ascending index order (a counting sort, so the order is the same on any thread count).
struct Bins {
    start: Vec<usize>,
    members: Vec<usize>,
}

impl Bins {
    fn new(grid: &Grid, pos: &Vec3Cols, domain: &Domain, par: bool) -> Self {
        let np = pos.len();
        let cell_of = |i: usize| grid.linear(grid.cell_of(pos.get(i), domain));
        let cells: Vec<usize> = if par {
            (0..np).into_par_iter().map(cell_of).collect()
        } else {
            (0..np).map(cell_of).collect()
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
        Self { start, members }
    }

    fn cell(&self, c: usize) -> &[usize] {
        &self.members[self.start[c]..self.start[c + 1]]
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

/// What every part of a build reads.
struct Search<'a> {
    pos: &'a Vec3Cols,
    radius: &'a [f64],
    kind: &'a [Kind],
    domain: &'a Domain,
    skin: f64,
    grid: Grid,
    bins: Bins,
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
    fn flush<L: Real>(&self, c: &mut Candidates, out_i: &mut Vec<u32>, out_j: &mut Vec<u32>) {
        let (ci, cj) = (&c.i, &c.j);
        select_within::<L>(self.pos, self.radius, self.domain, self.skin, ci, cj, |q| {
            out_i.push(ci[q]);
            out_j.push(cj[q]);
        });
        c.i.clear();
        c.j.clear();
    }

    /// The pairs of cells `c0..c1` (linear order, x fastest) with the half stencil: each
    /// cell with itself (j after i) and its 13 forward neighbours, so every pair is
    /// visited once without a j > i test.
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

    /// Fewer than three cells along a periodic axis: neighbours coincide, so every
    /// particle visits the distinct cells of its full stencil and keeps j > i.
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

impl NeighborList {
    /// Rebuild from the current positions. Pairs of two kinematic particles are left out
    /// (their relative motion is prescribed, so they exert nothing the scene uses).
    ///
    /// Candidates are tested in blocks of `L::WIDTH` lanes (`f64`: the scalar reference).
    /// From `parallel_min` particles the cells are split into ranges built in parallel and
    /// concatenated in cell order. Lanes give the scalar answers and the ranges keep the
    /// order, so the list is the same pair for pair on every path.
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
        let grid = Grid::new(pos, domain, interaction_range(radius, self.skin))?;
        let bins = Bins::new(&grid, pos, domain, par);
        let search = Search {
            pos,
            radius,
            kind,
            domain,
            skin: self.skin,
            grid,
            bins,
        };
        self.i.clear();
        self.j.clear();
        let half_ok = (0..3).all(|k| !domain.periodic[k] || search.grid.n[k] >= 3);
        if !half_ok {
            search.full_stencil::<L>(&mut self.i, &mut self.j);
        } else {
            let stencil = HalfStencil::new(&search.grid, domain);
            let ncell = search.grid.cells();
            if par {
                // About BUILD_CHUNK particles' cells per task.
                let per = (ncell * BUILD_CHUNK).div_ceil(np.max(1)).max(1);
                let parts: Vec<(Vec<u32>, Vec<u32>)> = (0..ncell.div_ceil(per))
                    .into_par_iter()
                    .map(|t| {
                        let (mut vi, mut vj) = (Vec::new(), Vec::new());
                        let cells = (t * per, ((t + 1) * per).min(ncell));
                        search.cell_range::<L>(&stencil, cells, &mut vi, &mut vj);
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
                search.cell_range::<L>(&stencil, (0, ncell), &mut self.i, &mut self.j);
            }
        }
        self.ref_pos = pos.clone();
        self.rmax = radius.iter().cloned().fold(0.0, f64::max);
        self.builds += 1;
        Ok(())
    }
}
