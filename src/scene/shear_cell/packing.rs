//! The initial packing of the flow: diameters drawn from the size distribution, placed by
//! random sequential addition.

use crate::engine::domain::Domain;
use crate::engine::rng::Rng;

/// Draw a diameter ratio in [a, b], uniform by number or by mass (∝ D³ weighting:
/// the CDF of D by mass is (D⁴ − a⁴)/(b⁴ − a⁴)).
pub(super) fn draw_ratio(rng: &mut Rng, a: f64, b: f64, by_mass: bool) -> f64 {
    let u = rng.uniform();
    if by_mass {
        (a.powi(4) + u * (b.powi(4) - a.powi(4))).powf(0.25)
    } else {
        a + u * (b - a)
    }
}

/// Random sequential addition of spheres (given radii, largest first) in a box periodic
/// in x and y, centres in [zlo, zhi]. `None` if some sphere finds no place in 20 000 tries.
pub(super) fn random_sequential(
    radii: &[f64],
    l: [f64; 2],
    zlo: f64,
    zhi: f64,
    rng: &mut Rng,
) -> Option<Vec<[f64; 3]>> {
    let rmax = radii.iter().cloned().fold(0.0, f64::max);
    let box_xy = Domain::new([0.0; 3], [l[0], l[1], 0.0], [true, true, false]).ok()?;
    let cell = 2.0 * rmax;
    let n = [
        ((l[0] / cell).floor() as usize).max(1),
        ((l[1] / cell).floor() as usize).max(1),
        (((zhi - zlo) / cell).floor() as usize + 1).max(1),
    ];
    let w = [l[0] / n[0] as f64, l[1] / n[1] as f64, cell];
    let mut grid: Vec<Vec<usize>> = vec![Vec::new(); n[0] * n[1] * n[2]];
    let mut out: Vec<[f64; 3]> = Vec::with_capacity(radii.len());
    let cell_of = |p: [f64; 3]| {
        [
            ((p[0] / w[0]) as usize).min(n[0] - 1),
            ((p[1] / w[1]) as usize).min(n[1] - 1),
            (((p[2] - zlo) / w[2]) as usize).min(n[2] - 1),
        ]
    };
    for (k, &r) in radii.iter().enumerate() {
        let mut ok = false;
        for _ in 0..20_000 {
            let p = [
                rng.range(0.0, l[0]),
                rng.range(0.0, l[1]),
                rng.range(zlo, zhi),
            ];
            let c = cell_of(p);
            let mut clear = true;
            'search: for dz in -1i64..=1 {
                let cz = c[2] as i64 + dz;
                if cz < 0 || cz >= n[2] as i64 {
                    continue;
                }
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let cx = (c[0] as i64 + dx).rem_euclid(n[0] as i64) as usize;
                        let cy = (c[1] as i64 + dy).rem_euclid(n[1] as i64) as usize;
                        for &o in &grid[cx + n[0] * (cy + n[1] * cz as usize)] {
                            let q = out[o];
                            let dd = box_xy.min_image([q[0] - p[0], q[1] - p[1], q[2] - p[2]]);
                            let s = r + radii[o];
                            if dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2] < s * s {
                                clear = false;
                                break 'search;
                            }
                        }
                    }
                }
            }
            if clear {
                let c = cell_of(p);
                grid[c[0] + n[0] * (c[1] + n[1] * c[2])].push(k);
                out.push(p);
                ok = true;
                break;
            }
        }
        if !ok {
            return None;
        }
    }
    Some(out)
}
