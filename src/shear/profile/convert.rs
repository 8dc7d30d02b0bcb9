//! A profile as the shear cell's spec and the run's sampling and stopping rules.

use super::{DampingMode, PlatformLayer, PlatformSizes, Profile, SizeDistribution};

impl Profile {
    /// The shear cell this profile describes.
    pub fn cell_spec(&self) -> crate::scene::shear_cell::ShearCellSpec {
        use crate::engine::contact::material::{Damping, DampingStiffness, Material};
        let m = &self.material;
        let damping = match m.damping {
            DampingMode::Restitution => Damping::Restitution,
            DampingMode::SeedFormulaTangent => Damping::SeedFormula {
                stiffness: DampingStiffness::Tangent,
            },
            DampingMode::SeedFormulaSecant => Damping::SeedFormula {
                stiffness: DampingStiffness::Secant,
            },
        };
        crate::scene::shear_cell::ShearCellSpec {
            material: Material {
                young_pa: m.young_pa,
                poisson: m.poisson,
                density_kg_m3: m.density_kg_m3,
                friction: m.friction,
                restitution: m.restitution,
                damping,
                rigid: false,
            },
            d_m: self.particles.d_m,
            dmin_ratio: self.particles.dmin_ratio,
            dmax_ratio: self.particles.dmax_ratio,
            by_mass: self.particles.distribution == SizeDistribution::Mass,
            seed: self.particles.seed,
            lx_d: self.cell.lx_d,
            ly_d: self.cell.ly_d,
            height_d: self.cell.height_d,
            particles: self.cell.particles,
            random_platform: self.cell.platform_layer == PlatformLayer::Random,
            initial_solid_fraction: self.cell.initial_solid_fraction,
            sigma_n_pa: self.drive.sigma_n_pa,
            shear_velocity_m_per_s: self.drive.shear_velocity_m_per_s,
            servo_max_speed_ratio: self.drive.servo_max_speed_ratio,
            servo_relaxation_strain: self.drive.servo_relaxation_strain,
            servo_inertia_strain: self.drive.servo_inertia_strain,
            steps_per_contact: self.time.steps_per_contact,
            impact_speed_m_per_s: self.time.explicit_impact_speed_m_per_s(),
            skin_d: self.time.skin_d,
            precision: self.time.precision,
            max_overlap_ratio: self.time.max_overlap_ratio,
            model: crate::scene::shear_cell::spec::CellModel {
                rotation: self.model.rotation,
                friction: self.model.friction,
                damping: self.model.damping,
                ledger: self.model.ledger,
                local_damping: self.model.local_damping,
            },
            platforms: crate::scene::shear_cell::spec::PlatformOptions {
                monodisperse: self.cell.platform_sizes == PlatformSizes::Mono,
                lattice: self.cell.platform_lattice,
                undamped: !self.cell.platform_damping,
                frozen: self.cell.platform_frozen_depth_d.map(|depth_d| {
                    crate::scene::shear_cell::spec::FrozenPlatforms {
                        depth_d,
                        after_strain: self
                            .cell
                            .platform_freeze_strain
                            .unwrap_or(super::schema::DEFAULT_FREEZE_STRAIN),
                    }
                }),
            },
        }
    }

    /// The sampling and stopping rules this profile asks for.
    pub fn run_settings(&self) -> crate::shear::run::RunSettings {
        let m = &self.measure;
        crate::shear::run::RunSettings {
            sample_every_strain: m.sample_every_strain,
            min_strain: m.min_strain,
            batches: m.batches,
            tol_shear_rate_rel: m.tol_shear_rate_rel,
            tol_void_ratio_rel: m.tol_void_ratio_rel,
            max_strain: m.max_strain,
            kinetic_stress: self.model.kinetic_stress,
            sphere: crate::measure::SpherePlacement {
                center_d: m.sphere_center_d,
                radius_d: m.sphere_radius_d,
            },
        }
    }

    /// When to write snapshots (`output.snapshots_every_*`), if at all.
    pub fn snapshots(&self) -> Option<crate::shear::snapshot::Every> {
        let o = &self.output;
        let every = crate::shear::snapshot::Every {
            strain: o.snapshots_every_strain,
            steps: o.snapshots_every_steps,
        };
        (every.strain.is_some() || every.steps.is_some()).then_some(every)
    }
}
