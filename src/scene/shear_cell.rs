//! The seed paper's plane-shear cell (its §2 and Figure 1).
//!
//! A box periodic in x and y, Lx × Ly, between two platforms of particles:
//! - the bottom platform (the paper's red particles, group [`BOTTOM`]) is kinematic and
//!   moves only horizontally, in −x, at the prescribed shear velocity V, without rotation;
//! - the top platform (green, group [`TOP`]) is one rigid body moving only in z, driven by
//!   a servo so that the vertical stress it feels equals the target σn;
//! - the flow particles (group [`FLOW`]) between them; no gravity (after Da Cruz et al.
//!   2005, as the paper).
//!
//! Each platform is one layer of particles of the flow's size distribution on a square
//! lattice of spacing ≈ d (jittered in the plane for `random` layers), which makes the
//! platforms bumpy. The flow starts as a random sequential packing at a low solid
//! fraction with a linear velocity profile; the servo then closes the cell.
//!
//! Servo law: the top platform is a damped rigid body under a constant load,
//!   M dw/dt = F_flow − σ_target A − c w,   |w| ≤ w_max,
//! with M the platform's own mass, A = Lx Ly, F_flow the vertical force the flow exerts on
//! it, c = σ_target A / V (a lid that meets nothing would sink at V) and the speed limit
//! w_max = `servo_max_speed_ratio` · V, which keeps the start-up compression gentle.
//! Over a window T the lid's mean stress is exactly σ_target + (M Δw + c Δz)/(A T): the
//! drag term is the mean lid speed over V, so ⟨F_flow⟩/A → σ_target like 1/T. History:
//! a velocity servo reacting to the instantaneous stress with PFC's stiffness-based gain
//! shook a static packing (kinetic energy stayed near the elastic energy); a drag of
//! 2√(M k), k the stiffness of one contact layer, made the lid crawl; a drag of σA/w_max
//! biased the mean stress by ±2 % over 4 strain units while the gap breathed.

use crate::engine::contact::material::{Material, PairCoeffs};
use crate::engine::contact::{hertz_contact_time, LawParts};
use crate::engine::domain::Domain;
use crate::engine::neighbor::HorizontalFlow;
use crate::engine::rng::Rng;
use crate::engine::sim::{SimConfig, Simulation};
use crate::engine::store::{Kind, ParticleInit, Particles};
use crate::error::{Error, Result};

pub const FLOW: u16 = 0;
pub const BOTTOM: u16 = 1;
pub const TOP: u16 = 2;

/// Everything that defines a shear cell run's physics (a profile maps onto this).
#[derive(Clone, Debug, PartialEq)]
pub struct ShearCellSpec {
    pub material: Material,
    pub d_m: f64,
    pub dmin_ratio: f64,
    pub dmax_ratio: f64,
    /// Diameters uniform by mass (true) or by number (false).
    pub by_mass: bool,
    pub seed: u64,
    pub lx_d: f64,
    pub ly_d: f64,
    /// Nominal platform-to-platform height (the start is looser; the servo closes it).
    pub height_d: f64,
    /// Total particles, platforms included.
    pub particles: usize,
    /// Jitter the platform lattice in the plane.
    pub random_platform: bool,
    pub initial_solid_fraction: f64,
    pub sigma_n_pa: f64,
    pub shear_velocity_m_per_s: f64,
    pub servo_max_speed_ratio: f64,
    pub steps_per_contact: f64,
    /// Impact speed for the time step; `None`: the shear velocity V, the largest relative
    /// speed the drive imposes.
    pub impact_speed_m_per_s: Option<f64>,
    pub skin_d: f64,
    pub max_overlap_ratio: f64,
}

impl ShearCellSpec {
    /// The paper's 9d × 9d × 10d, 912-particle cell of Table 1 polystyrene.
    pub fn seed(d_m: f64, sigma_n_pa: f64, shear_velocity_m_per_s: f64) -> Self {
        Self {
            material: Material::seed_polystyrene(),
            d_m,
            dmin_ratio: 0.81,
            dmax_ratio: 1.13,
            by_mass: false,
            seed: 1,
            lx_d: 9.0,
            ly_d: 9.0,
            height_d: 10.0,
            particles: 912,
            random_platform: false,
            initial_solid_fraction: 0.35,
            sigma_n_pa,
            shear_velocity_m_per_s,
            servo_max_speed_ratio: 0.2,
            steps_per_contact: 50.0,
            impact_speed_m_per_s: None,
            skin_d: 0.15,
            max_overlap_ratio: 0.1,
        }
    }
}

/// Draw a diameter ratio in [a, b], uniform by number or by mass (∝ D³ weighting:
/// the CDF of D by mass is (D⁴ − a⁴)/(b⁴ − a⁴)).
fn draw_ratio(rng: &mut Rng, a: f64, b: f64, by_mass: bool) -> f64 {
    let u = rng.uniform();
    if by_mass {
        (a.powi(4) + u * (b.powi(4) - a.powi(4))).powf(0.25)
    } else {
        a + u * (b - a)
    }
}

/// The running cell: the simulation plus the platforms' state and the servo.
#[derive(Clone, Debug)]
pub struct ShearCell {
    pub sim: Simulation,
    pub spec: ShearCellSpec,
    pub lx: f64,
    pub ly: f64,
    /// z of the bottom and top platform centre planes.
    pub bottom_z: f64,
    pub lid_z: f64,
    pub lid_velocity: f64,
    /// Lid mass (kg), damping (N s/m) and speed limit (m/s).
    pub lid_mass: f64,
    pub lid_damping: f64,
    pub servo_w_max: f64,
    /// Stress the lid felt in the last step (Pa), vertical force over area.
    pub lid_stress_pa: f64,
    /// Accumulated nominal shear strain ∫ V/h dt.
    pub strain: f64,
    pub target_sigma_pa: f64,
    /// ∫ σ_lid dt since the start (Pa s): its differences give exact time averages of the
    /// stress the lid felt, every step counted.
    pub lid_stress_integral: f64,
}

impl ShearCell {
    pub fn new(spec: &ShearCellSpec) -> Result<Self> {
        let s = spec;
        s.material.validate("material")?;
        let d = s.d_m;
        let lx = s.lx_d * d;
        let ly = s.ly_d * d;
        let mut rng = Rng::new(s.seed);
        let nx = s.lx_d.round().max(1.0) as usize;
        let ny = s.ly_d.round().max(1.0) as usize;
        let n_plat = nx * ny;
        if s.particles <= 2 * n_plat {
            return Err(Error::invalid(
                "cell.particles",
                s.particles,
                &format!(
                    "more than the {} platform particles of a {nx} × {ny} lattice each side",
                    2 * n_plat
                ),
            ));
        }
        let n_flow = s.particles - 2 * n_plat;
        let rmax = 0.5 * s.dmax_ratio * d;
        let mut radii: Vec<f64> = (0..n_flow)
            .map(|_| 0.5 * d * draw_ratio(&mut rng, s.dmin_ratio, s.dmax_ratio, s.by_mass))
            .collect();
        // Place large particles first: random sequential addition packs them more easily.
        radii.sort_by(|a, b| b.total_cmp(a));
        let v_solid: f64 = radii
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
            .sum();
        // Flow region between the platforms' particle tops; its height sets φ0.
        let gap = v_solid / (s.initial_solid_fraction * lx * ly);
        let bottom_z = 0.0;
        let zlo = bottom_z + 2.0 * rmax;
        let lid_z = (zlo + gap + 2.0 * rmax).max(s.height_d * d);
        let zhi = lid_z - 2.0 * rmax;

        let mut p = Particles::new();
        let base = ParticleInit {
            pos: [0.0; 3],
            vel: [0.0; 3],
            omega: [0.0; 3],
            radius: 0.5 * d,
            density: s.material.density_kg_m3,
            kind: Kind::Kinematic,
            material: 0,
            group: BOTTOM,
        };
        let v = s.shear_velocity_m_per_s;
        for (group, z, vel) in [(BOTTOM, bottom_z, [-v, 0.0, 0.0]), (TOP, lid_z, [0.0; 3])] {
            for iy in 0..ny {
                for ix in 0..nx {
                    let (mut x, mut y) = (
                        (ix as f64 + 0.5) * lx / nx as f64,
                        (iy as f64 + 0.5) * ly / ny as f64,
                    );
                    if s.random_platform {
                        x += rng.range(-0.25, 0.25) * lx / nx as f64;
                        y += rng.range(-0.25, 0.25) * ly / ny as f64;
                    }
                    p.push(ParticleInit {
                        pos: [x, y, z],
                        vel,
                        radius: 0.5
                            * d
                            * draw_ratio(&mut rng, s.dmin_ratio, s.dmax_ratio, s.by_mass),
                        group,
                        ..base
                    });
                }
            }
        }
        let placed = random_sequential(&radii, [lx, ly], zlo, zhi, &mut rng).ok_or_else(|| {
            Error::invalid(
                "cell.initial_solid_fraction",
                s.initial_solid_fraction,
                "a value random sequential addition reaches for these particles (try <= 0.3)",
            )
        })?;
        for (pos, &r) in placed.iter().zip(&radii) {
            // A linear shear profile from −V at the bottom to 0 at the lid, plus a little noise.
            let frac = (pos[2] - bottom_z) / (lid_z - bottom_z);
            let vel = [
                -v * (1.0 - frac) + 0.01 * v * rng.normal(),
                0.01 * v * rng.normal(),
                0.01 * v * rng.normal(),
            ];
            p.push(ParticleInit {
                pos: *pos,
                vel,
                radius: r,
                kind: Kind::Free,
                group: FLOW,
                ..base
            });
        }

        let coeffs = PairCoeffs::mix(&s.material, &s.material)?;
        let rmin = 0.5 * s.dmin_ratio * d;
        let mmin = s.material.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * rmin.powi(3);
        let v_imp = s.impact_speed_m_per_s.unwrap_or(v);
        if !(v_imp.is_finite() && v_imp > 0.0) {
            return Err(Error::invalid(
                "time.impact_speed_m_per_s",
                v_imp,
                "a speed > 0 (or 0 to use the shear velocity)",
            ));
        }
        let tc = hertz_contact_time(0.5 * mmin, 0.5 * rmin, coeffs.e_star, v_imp);
        let dt = tc / s.steps_per_contact;
        let mut cfg = SimConfig::new(dt, s.skin_d * d);
        cfg.parts = LawParts {
            friction: s.material.friction > 0.0,
            damping: s.material.restitution < 1.0,
        };
        cfg.max_overlap_ratio = s.max_overlap_ratio;
        // The platforms inject energy all the time; the ledger is audited by the run.
        cfg.check_every = 0;
        let dom = Domain::new([0.0, 0.0, 0.0], [lx, ly, 0.0], [true, true, false])?;
        let mut sim = Simulation::new(p, dom, vec![s.material], vec![], cfg)?;
        // The platforms impose u = −V at the bottom and 0 at the lid; with it the
        // neighbour list is rebuilt for the flow's departures from that shear only.
        sim.reference_flow = Some(HorizontalFlow {
            u0: [-v, 0.0],
            z0: bottom_z,
            gradient: [v / (lid_z - bottom_z), 0.0],
        });

        let area = lx * ly;
        let lid_mass: f64 = (0..sim.particles.len())
            .filter(|&i| sim.particles.cold.group[i] == TOP)
            .map(|i| sim.particles.cold.mass[i])
            .sum();
        let servo_w_max = s.servo_max_speed_ratio * v;
        let lid_damping = s.sigma_n_pa * area / v;
        Ok(Self {
            sim,
            spec: s.clone(),
            lx,
            ly,
            bottom_z,
            lid_z,
            lid_velocity: 0.0,
            lid_mass,
            lid_damping,
            servo_w_max,
            lid_stress_pa: 0.0,
            strain: 0.0,
            target_sigma_pa: s.sigma_n_pa,
            lid_stress_integral: 0.0,
        })
    }

    pub fn area(&self) -> f64 {
        self.lx * self.ly
    }

    /// Platform-to-platform distance (centre planes).
    pub fn height(&self) -> f64 {
        self.lid_z - self.bottom_z
    }

    /// One step: the simulation, then the servo sets the lid velocity for the next one.
    pub fn step(&mut self) -> Result<()> {
        let dt = self.sim.config.dt;
        self.sim.step()?;
        self.lid_z += self.lid_velocity * dt;
        self.strain += self.spec.shear_velocity_m_per_s * dt / self.height();
        let area = self.area();
        // The lid's particles are kinematic: visit only those (ascending, as a scan of
        // all particles would).
        let lid: Vec<usize> = self
            .sim
            .kinematic()
            .iter()
            .map(|&i| i as usize)
            .filter(|&i| self.sim.particles.cold.group[i] == TOP)
            .collect();
        let h = &mut self.sim.particles.hot;
        let mut fz = 0.0;
        for &i in &lid {
            fz += h.force.z[i];
        }
        // The flow pushes the lid up (fz > 0); compressive stress positive.
        self.lid_stress_pa = fz / area;
        self.lid_stress_integral += self.lid_stress_pa * dt;
        let accel = ((self.lid_stress_pa - self.target_sigma_pa) * area
            - self.lid_damping * self.lid_velocity)
            / self.lid_mass;
        let w = (self.lid_velocity + accel * dt).clamp(-self.servo_w_max, self.servo_w_max);
        self.lid_velocity = w;
        for &i in &lid {
            h.vel.z[i] = w;
        }
        Ok(())
    }

    /// Change the target stress (a servo step); the lid drag follows so that the free
    /// terminal speed stays V.
    pub fn set_target_stress(&mut self, sigma_n_pa: f64) -> Result<()> {
        if !(sigma_n_pa.is_finite() && sigma_n_pa > 0.0) {
            return Err(Error::invalid(
                "drive.sigma_n_pa",
                sigma_n_pa,
                "a finite stress > 0 Pa",
            ));
        }
        self.target_sigma_pa = sigma_n_pa;
        self.lid_damping = sigma_n_pa * self.area() / self.spec.shear_velocity_m_per_s;
        Ok(())
    }

    /// Particle `i` as it is now, to build a copy of the cell from.
    fn particle_init(&self, i: usize) -> ParticleInit {
        let (h, c) = (&self.sim.particles.hot, &self.sim.particles.cold);
        ParticleInit {
            pos: h.pos.get(i),
            vel: h.vel.get(i),
            omega: h.omega.get(i),
            radius: c.radius[i],
            density: self.spec.material.density_kg_m3,
            kind: c.kind[i],
            material: c.material[i],
            group: c.group[i],
        }
    }

    /// A simulation of `p` in an lx × ly periodic box with this cell's materials (contact
    /// history starts afresh).
    fn sim_like(&self, p: Particles, lx: f64, ly: f64, config: SimConfig) -> Result<Simulation> {
        let dom = Domain::new([0.0; 3], [lx, ly, 0.0], [true, true, false])?;
        Simulation::new(p, dom, self.sim.materials.clone(), vec![], config)
    }

    /// The cell copied `nx` × `ny` times in x and y (platforms and lid included, the lid
    /// still one body): a large scene with the same state. Contact history starts afresh.
    pub fn tiled(&self, nx: usize, ny: usize) -> Result<ShearCell> {
        if nx == 0 || ny == 0 {
            return Err(Error::invalid(
                "tiles",
                format!("{nx} x {ny}"),
                "at least 1 x 1",
            ));
        }
        let (lx, ly) = (self.lx * nx as f64, self.ly * ny as f64);
        let mut p = Particles::new();
        for ty in 0..ny {
            for tx in 0..nx {
                for i in 0..self.sim.particles.len() {
                    let mut init = self.particle_init(i);
                    init.pos[0] += tx as f64 * self.lx;
                    init.pos[1] += ty as f64 * self.ly;
                    p.push(init);
                }
            }
        }
        let mut sim = self.sim_like(p, lx, ly, self.sim.config)?;
        sim.reference_flow = self.sim.reference_flow;
        let k = (nx * ny) as f64;
        let mut spec = self.spec.clone();
        spec.lx_d *= nx as f64;
        spec.ly_d *= ny as f64;
        spec.particles *= nx * ny;
        Ok(ShearCell {
            sim,
            spec,
            lx,
            ly,
            lid_mass: self.lid_mass * k,
            lid_damping: self.lid_damping * k,
            ..self.clone()
        })
    }

    /// The same state at mean diameter `d_m`: every length scaled by s = d_m / d, velocities
    /// kept, spins divided by s, time step and skin scaled by s, lid mass by s³ and its
    /// drag by s² — the paper's "all particles were scaled by the same percentage" applied
    /// to a running state. At fixed σn, density and modulus the dynamics are then
    /// self-similar (the contact law has no other length; Eq. 2 scales exactly), which is
    /// the paper's γ̇d collapse. Contact history starts afresh (it relaxes within a contact
    /// time) and the energy ledger restarts at zero.
    pub fn rescaled(&self, d_m: f64) -> Result<ShearCell> {
        if !(d_m.is_finite() && d_m > 0.0) {
            return Err(Error::invalid("particles.d_m", d_m, "a diameter > 0 m"));
        }
        let s = d_m / self.spec.d_m;
        let mut p = Particles::new();
        for i in 0..self.sim.particles.len() {
            let mut init = self.particle_init(i);
            init.pos = init.pos.map(|x| x * s);
            init.omega = init.omega.map(|w| w / s);
            init.radius *= s;
            p.push(init);
        }
        let (lx, ly) = (self.lx * s, self.ly * s);
        let mut config = self.sim.config;
        config.dt *= s;
        config.skin *= s;
        let mut sim = self.sim_like(p, lx, ly, config)?;
        sim.reference_flow = self.sim.reference_flow.map(|f| HorizontalFlow {
            u0: f.u0,
            z0: f.z0 * s,
            gradient: [f.gradient[0] / s, f.gradient[1] / s],
        });
        let mut spec = self.spec.clone();
        spec.d_m = d_m;
        Ok(ShearCell {
            sim,
            spec,
            lx,
            ly,
            bottom_z: self.bottom_z * s,
            lid_z: self.lid_z * s,
            lid_mass: self.lid_mass * s * s * s,
            lid_damping: self.lid_damping * s * s,
            lid_stress_integral: self.lid_stress_integral * s,
            ..self.clone()
        })
    }

    /// Change the shear velocity V mid-run (void-ratio targeting continues from the
    /// current state): the bottom platform, the lid's drag and speed limit, the reference
    /// flow and — when the time step follows V — the time step are updated together.
    pub fn set_shear_velocity(&mut self, v: f64) -> Result<()> {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::invalid(
                "drive.shear_velocity_m_per_s",
                v,
                "a finite speed > 0 m/s",
            ));
        }
        let old = self.spec.shear_velocity_m_per_s;
        self.spec.shear_velocity_m_per_s = v;
        let (h, c) = (&mut self.sim.particles.hot, &self.sim.particles.cold);
        for i in 0..c.group.len() {
            if c.group[i] == BOTTOM {
                h.vel.x[i] = -v;
            }
        }
        self.servo_w_max = self.spec.servo_max_speed_ratio * v;
        self.lid_damping = self.target_sigma_pa * self.area() / v;
        let h = self.height();
        if let Some(f) = &mut self.sim.reference_flow {
            f.u0[0] = -v;
            f.gradient[0] = v / h;
        }
        if self.spec.impact_speed_m_per_s.is_none() {
            // tc ∝ v^(-1/5) (Hertz).
            self.sim.config.dt *= (old / v).powf(0.2);
        }
        Ok(())
    }

    /// Run until the nominal strain has grown by `strain`.
    pub fn run_strain(&mut self, strain: f64) -> Result<()> {
        let end = self.strain + strain;
        while self.strain < end {
            self.step()?;
        }
        Ok(())
    }

    pub fn run(&mut self, steps: u64) -> Result<()> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }
}

/// Random sequential addition of spheres (given radii, largest first) in a box periodic
/// in x and y, centres in [zlo, zhi]. `None` if some sphere finds no place in 20 000 tries.
fn random_sequential(
    radii: &[f64],
    l: [f64; 2],
    zlo: f64,
    zhi: f64,
    rng: &mut Rng,
) -> Option<Vec<[f64; 3]>> {
    let rmax = radii.iter().cloned().fold(0.0, f64::max);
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
                            let mut dd = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
                            for a in 0..2 {
                                dd[a] -= l[a] * (dd[a] / l[a]).round();
                            }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh cell (no contact history yet) rescaled by an exact power of two runs the
    /// same trajectory, scaled: positions ×s and velocities equal, bitwise.
    #[test]
    fn rescaled_by_a_power_of_two_is_the_same_run() {
        let mut a = ShearCell::new(&ShearCellSpec::seed(0.04, 950.0, 3.0)).unwrap();
        let mut b = a.rescaled(0.01).unwrap();
        assert_eq!(b.spec.d_m, 0.01);
        a.run(300).unwrap();
        b.run(300).unwrap();
        let (pa, pb) = (&a.sim.particles, &b.sim.particles);
        assert_eq!(pa.len(), pb.len());
        for i in 0..pa.len() {
            let (xa, xb) = (pa.hot.pos.get(i), pb.hot.pos.get(i));
            let (va, vb) = (pa.hot.vel.get(i), pb.hot.vel.get(i));
            for k in 0..3 {
                assert_eq!((xa[k] * 0.25).to_bits(), xb[k].to_bits(), "particle {i}");
                assert_eq!(va[k].to_bits(), vb[k].to_bits(), "particle {i}");
            }
        }
        assert_eq!((a.lid_z * 0.25).to_bits(), b.lid_z.to_bits());
        assert_eq!(a.strain.to_bits(), b.strain.to_bits());
    }

    #[test]
    fn rescaled_rejects_a_bad_diameter() {
        let a = ShearCell::new(&ShearCellSpec::seed(0.04, 950.0, 3.0)).unwrap();
        let e = a.rescaled(-1.0).unwrap_err().to_string();
        assert!(e.contains("particles.d_m"), "{e}");
    }
}
