//! Volume of spherical particles inside a spherical measurement region.
//!
//! The seed paper takes its void ratio from a "measurement sphere" (paper §2). Here
//! each particle contributes the exact volume of its intersection with that sphere,
//! so particles cut by the surface count with the fraction that lies inside instead
//! of all-or-nothing.
//!
//! Sources:
//! - Two-sphere intersection (a lens made of two spherical caps): E. W. Weisstein,
//!   "Sphere-Sphere Intersection", MathWorld; the cap volume `π h² (3 r − h) / 3` is
//!   from "Spherical Cap", MathWorld.
//! - Void ratio: the paper reports the soil-mechanics void ratio e = V_voids / V_solids
//!   (paper Tables 1–2) and uses the solid fraction φ in paper Eq. 4; with
//!   φ = V_solids / V_region this is `e = (1 − φ) / φ`.
//! - Minimum-image convention for periodic axes: Allen & Tildesley, *Computer
//!   Simulation of Liquids* (1987), §1.5.
//!
//! Everything is in SI: lengths in m, volumes in m³.

use std::f64::consts::PI;
use std::fmt;

use crate::engine::domain::Domain;

/// Volume of a sphere of radius `radius_m`, in m³.
pub fn sphere_volume_m3(radius_m: f64) -> f64 {
    4.0 / 3.0 * PI * radius_m * radius_m * radius_m
}

/// Volume of a spherical cap of height `height_m` cut from a sphere of radius
/// `radius_m` (MathWorld "Spherical Cap").
fn cap_volume_m3(radius_m: f64, height_m: f64) -> f64 {
    PI * height_m * height_m * (3.0 * radius_m - height_m) / 3.0
}

/// Exact volume (m³) of the intersection of a particle sphere of radius `r_particle`
/// with a region sphere of radius `r_region`, their centres `center_distance` apart.
///
/// Cases: disjoint → 0; particle wholly inside the region → `4/3 π r³`; region wholly
/// inside the particle → `4/3 π Rm³`; otherwise the lens, the sum of two caps cut by
/// the plane of the intersection circle (MathWorld "Sphere-Sphere Intersection").
/// Returns NaN if any argument is negative or NaN (a radius or distance cannot be).
pub fn sphere_sphere_intersection_volume(
    r_particle: f64,
    r_region: f64,
    center_distance: f64,
) -> f64 {
    let (r, big_r, d) = (r_particle, r_region, center_distance);
    // Written as negated `>=` so that NaN inputs land here too.
    if !(r >= 0.0 && big_r >= 0.0 && d >= 0.0) {
        return f64::NAN;
    }
    if d >= r + big_r {
        return 0.0;
    }
    if d <= big_r - r {
        return sphere_volume_m3(r);
    }
    if d <= r - big_r {
        return sphere_volume_m3(big_r);
    }
    // Partial overlap, so d > |Rm − r| ≥ 0 and the division is safe. The plane of the
    // intersection circle lies a distance `a` from the region centre (MathWorld);
    // (Rm − r)(Rm + r) instead of Rm² − r² avoids cancellation for nearly equal radii.
    let a = (d * d + (big_r - r) * (big_r + r)) / (2.0 * d);
    let h_region = big_r - a;
    let h_particle = r - (d - a);
    cap_volume_m3(big_r, h_region) + cap_volume_m3(r, h_particle)
}

/// A measurement-region query refused because an input is outside its allowed range.
/// Fields mirror bagnold's `Error::Invalid`, so the conversion is one line.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometryError {
    /// Which input, e.g. `"radii_m[3]"`.
    pub field: String,
    /// The offending value, formatted.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

impl GeometryError {
    fn new(field: impl Into<String>, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

impl fmt::Display for GeometryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid {} = {}: allowed {}",
            self.field, self.value, self.allowed
        )
    }
}

impl std::error::Error for GeometryError {}

/// Checks the inputs shared by [`solids_volume_in_sphere`] and [`region_fraction`].
fn validate(
    center_m: [f64; 3],
    radius_m: f64,
    coords_m: [&[f64]; 3],
    radii_m: &[f64],
    periodic_m: [Option<f64>; 3],
) -> Result<(), GeometryError> {
    const AXES: [&str; 3] = ["xs_m", "ys_m", "zs_m"];
    let n = radii_m.len();
    for (name, values) in AXES.iter().zip(coords_m) {
        if values.len() != n {
            let allowed = format!("one entry per particle ({n}, the length of radii_m)");
            return Err(GeometryError::new(
                format!("{name}.len()"),
                values.len(),
                allowed,
            ));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(GeometryError::new(
                format!("{name}[{i}]"),
                values[i],
                "finite",
            ));
        }
    }
    if !(radius_m.is_finite() && radius_m > 0.0) {
        return Err(GeometryError::new("radius_m", radius_m, "finite and > 0"));
    }
    if let Some(k) = center_m.iter().position(|v| !v.is_finite()) {
        return Err(GeometryError::new(
            format!("center_m[{k}]"),
            center_m[k],
            "finite",
        ));
    }
    if let Some(i) = radii_m.iter().position(|r| !(r.is_finite() && *r >= 0.0)) {
        return Err(GeometryError::new(
            format!("radii_m[{i}]"),
            radii_m[i],
            "finite and >= 0",
        ));
    }
    let max_particle_radius_m = radii_m.iter().fold(0.0_f64, |a, &b| a.max(b));
    for (k, period) in periodic_m.iter().enumerate() {
        let Some(length_m) = *period else { continue };
        let field = format!("periodic_m[{k}]");
        if !(length_m.is_finite() && length_m > 0.0) {
            return Err(GeometryError::new(field, length_m, "finite and > 0"));
        }
        // Beyond this bound a second periodic image could reach the region.
        if radius_m + max_particle_radius_m > 0.5 * length_m {
            let allowed = format!(
                ">= 2 (radius_m + largest particle radius) = {} m; or shrink radius_m",
                2.0 * (radius_m + max_particle_radius_m)
            );
            return Err(GeometryError::new(field, length_m, allowed));
        }
    }
    Ok(())
}

/// Total solid volume (m³) inside the measurement sphere of centre `center_m` and radius
/// `radius_m`: the sum over particles of the exact particle–sphere intersection.
///
/// `periodic_m[k] = Some(L)` makes axis `k` periodic with length `L` (m), and distances
/// along it use the minimum image. That is exact only while region radius + particle
/// radius ≤ L/2, which is checked. Overlapping particles are counted once each, so
/// their shared volume is counted twice.
pub fn solids_volume_in_sphere(
    center_m: [f64; 3],
    radius_m: f64,
    xs_m: &[f64],
    ys_m: &[f64],
    zs_m: &[f64],
    radii_m: &[f64],
    periodic_m: [Option<f64>; 3],
) -> Result<f64, GeometryError> {
    validate(center_m, radius_m, [xs_m, ys_m, zs_m], radii_m, periodic_m)?;
    // The minimum image (Allen & Tildesley §1.5) of the box these periods describe.
    let domain = Domain::new(
        [0.0; 3],
        periodic_m.map(|p| p.unwrap_or(0.0)),
        periodic_m.map(|p| p.is_some()),
    )
    .expect("periods validated above");
    let mut solid_volume_m3 = 0.0;
    for (i, &r) in radii_m.iter().enumerate() {
        let [dx, dy, dz] = domain.min_image([
            xs_m[i] - center_m[0],
            ys_m[i] - center_m[1],
            zs_m[i] - center_m[2],
        ]);
        let distance_m = (dx * dx + dy * dy + dz * dz).sqrt();
        solid_volume_m3 += sphere_sphere_intersection_volume(r, radius_m, distance_m);
    }
    Ok(solid_volume_m3)
}

/// Solid content of a measurement region.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionFraction {
    /// Solid volume inside the region, m³.
    pub solid_volume_m3: f64,
    /// Volume of the region, m³.
    pub region_volume_m3: f64,
    /// Solid fraction φ = solid / region volume (dimensionless).
    pub solid_fraction: f64,
    /// Void ratio e = (1 − φ)/φ (dimensionless). `f64::INFINITY` when the region holds
    /// no solid (φ = 0), the limit of e as φ → 0⁺.
    pub void_ratio: f64,
}

impl RegionFraction {
    /// Builds the fractions from a solid volume and a region volume (both m³, region > 0).
    pub fn from_volumes(solid_volume_m3: f64, region_volume_m3: f64) -> Self {
        let solid_fraction = solid_volume_m3 / region_volume_m3;
        let void_ratio = if solid_fraction > 0.0 {
            (1.0 - solid_fraction) / solid_fraction
        } else {
            f64::INFINITY
        };
        Self {
            solid_volume_m3,
            region_volume_m3,
            solid_fraction,
            void_ratio,
        }
    }
}

/// Solid fraction and void ratio inside the measurement sphere; arguments as in
/// [`solids_volume_in_sphere`].
pub fn region_fraction(
    center_m: [f64; 3],
    radius_m: f64,
    xs_m: &[f64],
    ys_m: &[f64],
    zs_m: &[f64],
    radii_m: &[f64],
    periodic_m: [Option<f64>; 3],
) -> Result<RegionFraction, GeometryError> {
    let solid_volume_m3 =
        solids_volume_in_sphere(center_m, radius_m, xs_m, ys_m, zs_m, radii_m, periodic_m)?;
    Ok(RegionFraction::from_volumes(
        solid_volume_m3,
        sphere_volume_m3(radius_m),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use sphere_sphere_intersection_volume as lens;

    fn rel_err(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    /// MathWorld "Sphere-Sphere Intersection": the closed form
    /// V = π (R + r − d)² (d² + 2d(r + R) − 3(r − R)²) / (12 d), arranged differently
    /// from the cap sum under test.
    fn lens_closed_form(r: f64, big_r: f64, d: f64) -> f64 {
        let poly = d * d + 2.0 * d * (r + big_r) - 3.0 * (r - big_r).powi(2);
        PI * (big_r + r - d).powi(2) * poly / (12.0 * d)
    }

    /// Independent evaluation: both centres on the z axis, so each z-slice of the two
    /// balls is a pair of concentric discs whose overlap is the smaller disc.
    /// Composite Simpson over z; the integrand is piecewise quadratic with one kink.
    fn lens_by_slices(r: f64, big_r: f64, d: f64, n_intervals: usize) -> f64 {
        let (z_lo, z_hi) = ((-big_r).max(d - r), big_r.min(d + r));
        let area = |z: f64| {
            PI * (big_r * big_r - z * z)
                .min(r * r - (z - d) * (z - d))
                .max(0.0)
        };
        let h = (z_hi - z_lo) / n_intervals as f64;
        let inner: f64 = (1..n_intervals)
            .map(|k| (if k % 2 == 1 { 4.0 } else { 2.0 }) * area(z_lo + k as f64 * h))
            .sum();
        (area(z_lo) + area(z_hi) + inner) * h / 3.0
    }

    #[test]
    fn partial_overlap_matches_closed_form_and_slice_integration() {
        // Closed form: same geometry, different algebra, so only round-off separates
        // them (1e-12). Slices: Simpson loses to O(h²) at the kink; with 2e5 intervals
        // that is < 1e-8 relative, so 1e-7 leaves margin.
        let cases = [
            (0.02, 0.1, 0.1),     // particle straddling the surface
            (0.02, 0.1, 0.085),   // mostly inside
            (0.02, 0.1, 0.118),   // barely touching
            (0.05, 0.05, 0.03),   // equal radii
            (0.3, 0.1, 0.25),     // particle bigger than region
            (0.0201, 0.02, 1e-3), // nearly equal radii, nearly concentric
        ];
        for (r, big_r, d) in cases {
            let (v, closed) = (lens(r, big_r, d), lens_closed_form(r, big_r, d));
            let sliced = lens_by_slices(r, big_r, d, 200_000);
            assert!(
                rel_err(v, closed) < 1e-12,
                "{r} {big_r} {d}: {v} vs {closed}"
            );
            assert!(
                rel_err(v, sliced) < 1e-7,
                "{r} {big_r} {d}: {v} vs {sliced}"
            );
            assert!(v > 0.0 && v < sphere_volume_m3(r.min(big_r)));
        }
    }

    #[test]
    fn limiting_cases_are_exact_and_continuous() {
        let (r, big_r) = (0.01, 0.1);
        assert_eq!(lens(r, big_r, 0.2), 0.0);
        assert_eq!(lens(r, big_r, r + big_r), 0.0);
        assert_eq!(lens(r, big_r, 0.05), sphere_volume_m3(r));
        assert_eq!(lens(big_r, r, 0.05), sphere_volume_m3(r));
        assert_eq!(lens(r, r, 0.0), sphere_volume_m3(r));
        assert_eq!(lens(0.0, big_r, 0.05), 0.0);
        assert!(lens(-r, big_r, 0.05).is_nan() && lens(r, big_r, f64::NAN).is_nan());
        // Just inside each tangency the lens meets the limit: the change over δ = 1e-9 r
        // is O(δ) (relative 1e-7 bound) inside, O(δ²) outside.
        let eps = 1e-9 * r;
        assert!(rel_err(lens(r, big_r, big_r - r + eps), sphere_volume_m3(r)) < 1e-7);
        let outer = lens(r, big_r, big_r + r - eps);
        assert!((0.0..1e-12 * sphere_volume_m3(r)).contains(&outer));
    }

    /// Sites of a cubic lattice of edge `a` with the given basis, within `reach` of `c`.
    fn lattice(a: f64, basis: &[[f64; 3]], c: [f64; 3], reach: f64) -> [Vec<f64>; 3] {
        let n = (reach / a).ceil() as i64 + 1;
        let mut out = [Vec::new(), Vec::new(), Vec::new()];
        for (i, j, k) in
            (-n..=n).flat_map(|i| (-n..=n).flat_map(move |j| (-n..=n).map(move |k| (i, j, k))))
        {
            for b in basis {
                let p = [
                    (i as f64 + b[0]) * a,
                    (j as f64 + b[1]) * a,
                    (k as f64 + b[2]) * a,
                ];
                if (0..3).map(|q| (p[q] - c[q]).powi(2)).sum::<f64>() <= reach * reach {
                    (0..3).for_each(|q| out[q].push(p[q]));
                }
            }
        }
        out
    }

    fn lattice_fraction(a: f64, r: f64, basis: &[[f64; 3]], c: [f64; 3], rm: f64) -> f64 {
        let [xs, ys, zs] = lattice(a, basis, c, rm + r + a);
        let radii = vec![r; xs.len()];
        region_fraction(c, rm, &xs, &ys, &zs, &radii, [None; 3])
            .expect("valid lattice input")
            .solid_fraction
    }

    const SC: [[f64; 3]; 1] = [[0.0, 0.0, 0.0]];
    const FCC: [[f64; 3]; 4] = [[0.0; 3], [0.0, 0.5, 0.5], [0.5, 0.0, 0.5], [0.5, 0.5, 0.0]];

    /// Largest |φ − φ_exact| over three region centres (a lattice site, a generic
    /// off-lattice point, a cube-centre void) for a region of `rm_cells` cube edges.
    fn worst_lattice_error(basis: &[[f64; 3]], r_over_a: f64, exact: f64, rm_cells: f64) -> f64 {
        let a = 0.04;
        [[0.0, 0.0, 0.0], [0.31, 0.17, 0.43], [0.5, 0.5, 0.5]]
            .iter()
            .map(|c| {
                let c = [c[0] * a, c[1] * a, c[2] * a];
                (lattice_fraction(a, r_over_a * a, basis, c, rm_cells * a) - exact).abs()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn touching_lattices_give_their_packing_fraction() {
        // Tolerance. Cut particles count exactly, so the only error is how a finite
        // sphere samples a periodic structure (Gauss's sphere problem): in 3D the
        // lattice-point discrepancy of a ball of radius R grows like R^(1+ε) points
        // against R³ for the volume, so the relative error falls like (a/Rm)², and the
        // smooth particle profile only lowers the constant. Over Rm = 2a..16a the
        // observed constants are 0.10 (simple cubic) and 0.025 (FCC); the bounds are
        // 1.5× those. One bound C·(a/Rm)² over growing Rm shows the error shrinking.
        // Simple cubic: r = a/2, φ = π/6. FCC: nearest-neighbour distance a/√2 = 2r,
        // φ = π/(3√2).
        let lattices = [
            ("SC", &SC[..], 0.5, PI / 6.0, 0.15, 1e-2),
            (
                "FCC",
                &FCC[..],
                1.0 / (2.0 * 2f64.sqrt()),
                PI / (3.0 * 2f64.sqrt()),
                0.04,
                2e-3,
            ),
        ];
        for (name, basis, r_over_a, exact, c, rel_at_6) in lattices {
            for rm in [2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0] {
                let err = worst_lattice_error(basis, r_over_a, exact, rm);
                assert!(err < c / (rm * rm), "{name}, Rm = {rm} a: error {err}");
            }
            // At Rm = 6 cube edges: SC within 1% (observed 0.5%), FCC within 0.2%
            // (observed 0.07%).
            assert!(worst_lattice_error(basis, r_over_a, exact, 6.0) < rel_at_6 * exact);
            // Quadrupling Rm should cut the worst error ~16-fold; ask for 4.
            let err = |rm| worst_lattice_error(basis, r_over_a, exact, rm);
            assert!(
                err(16.0) < err(4.0) / 4.0 && err(8.0) < err(2.0) / 4.0,
                "{name}"
            );
        }
    }

    #[test]
    fn periodic_axis_uses_minimum_image() {
        // A particle just below the far end of a periodic x axis (L = 1 m) overlaps a
        // region near x = 0 exactly as its image at x − L does: 0.12 m from the centre.
        let (r, big_r, c, x) = (0.05, 0.2, [0.1, 0.5, 0.5], 0.98);
        let direct = lens(r, big_r, 0.12);
        let volume = |x: f64, per| {
            solids_volume_in_sphere(c, big_r, &[x], &[0.5], &[0.5], &[r], per).expect("valid")
        };
        let periodic = [Some(1.0), None, None];
        assert!(rel_err(volume(x, periodic), direct) < 1e-12);
        assert!(rel_err(volume(x + 3.0, periodic), direct) < 1e-12); // folds from afar
        assert_eq!(volume(x, [None; 3]), 0.0); // 0.88 m away without the period
    }

    #[test]
    fn periodic_lattice_through_boundary_matches_unbounded_lattice() {
        // A simple cubic lattice filling a periodic box of 8³ cells, region centred on a
        // box corner: the periodic images must rebuild the unbounded lattice to round-off.
        let (a, cells) = (0.04, 8usize);
        let site = |n: usize| (n as f64 + 0.5) * a;
        let all = 0..cells.pow(3);
        let xs: Vec<f64> = all.clone().map(|n| site(n % cells)).collect();
        let ys: Vec<f64> = all.clone().map(|n| site(n / cells % cells)).collect();
        let zs: Vec<f64> = all.map(|n| site(n / cells / cells)).collect();
        let radii = vec![0.5 * a; xs.len()];
        let l = cells as f64 * a;
        let got = region_fraction([0.0; 3], 3.0 * a, &xs, &ys, &zs, &radii, [Some(l); 3])
            .expect("valid input")
            .solid_fraction;
        // The same region relative to the sites, in an unbounded lattice.
        let want = lattice_fraction(a, 0.5 * a, &SC, [0.5 * a; 3], 3.0 * a);
        assert!(rel_err(got, want) < 1e-12, "{got} vs {want}");
    }

    #[test]
    fn region_fraction_and_void_ratio() {
        let f = RegionFraction::from_volumes(0.25, 1.0);
        assert_eq!((f.solid_fraction, f.void_ratio), (0.25, 3.0));
        let empty = region_fraction([0.0; 3], 1.0, &[], &[], &[], &[], [None; 3])
            .expect("an empty packing is valid");
        assert_eq!(
            (empty.solid_fraction, empty.void_ratio),
            (0.0, f64::INFINITY)
        );
        assert!(rel_err(empty.region_volume_m3, 4.0 / 3.0 * PI) < 1e-15);
    }

    #[test]
    fn invalid_input_is_reported_not_panicked() {
        // (region radius, xs, particle radius, periods, field named in the error)
        type Case<'a> = (f64, &'a [f64], f64, [Option<f64>; 3], &'a str);
        let ok = [0.0];
        let cases: [Case; 6] = [
            (1.0, &[0.0, 1.0], 0.1, [None; 3], "xs_m.len()"),
            (0.0, &ok, 0.1, [None; 3], "radius_m"),
            (1.0, &ok, -0.1, [None; 3], "radii_m[0]"),
            (1.0, &[f64::NAN], 0.1, [None; 3], "xs_m[0]"),
            (1.0, &ok, 0.1, [None, Some(-1.0), None], "periodic_m[1]"),
            (1.0, &ok, 0.1, [None, None, Some(2.0)], "periodic_m[2]"),
        ];
        for (rm, xs, r, per, field) in cases {
            let err = solids_volume_in_sphere([0.0; 3], rm, xs, &ok, &ok, &[r], per).err();
            assert_eq!(err.as_ref().map(|e| e.field.as_str()), Some(field));
            if field == "periodic_m[2]" {
                let message = err.map(|e| e.to_string()).unwrap_or_default();
                assert!(message.contains("= 2.2 m; or shrink radius_m"), "{message}");
            }
        }
    }
}
