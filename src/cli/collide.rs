//! `bagnold collide`: one impact, its rebound printed as text or JSON.

use bagnold::engine::contact::material::{Damping, DampingStiffness, Material};
use bagnold::scene::impact::{simulate, Impact};
use clap::{ArgGroup, ValueEnum};

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum DampingArg {
    /// β solved so the head-on rebound equals ε exactly (the default).
    Restitution,
    /// The paper's Eq. 3c as printed (linear-spring β), with --damping-stiffness.
    SeedFormula,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum StiffnessArg {
    Tangent,
    Secant,
}

#[derive(clap::Args, Debug)]
#[command(group(ArgGroup::new("other").args(["diameter2", "wall"])))]
pub struct Args {
    /// Diameter of sphere 1 (m).
    #[arg(long, default_value_t = 0.04, allow_negative_numbers = true)]
    diameter: f64,
    /// Diameter of sphere 2 (m); defaults to --diameter.
    #[arg(long, allow_negative_numbers = true)]
    diameter2: Option<f64>,
    /// Impact a rigid flat wall instead of a second sphere.
    #[arg(long)]
    wall: bool,
    /// Relative approach speed (m/s).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    speed: f64,
    /// Angle of the approach velocity from the contact normal (degrees).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    angle_deg: f64,
    /// Initial spin of sphere 1 about the axis normal to the plane of impact (rad/s).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    spin: f64,
    /// Young's modulus (Pa). Default: the paper's Table 1.
    #[arg(long, default_value_t = 3.25e9, allow_negative_numbers = true)]
    young: f64,
    #[arg(long, default_value_t = 0.34, allow_negative_numbers = true)]
    poisson: f64,
    /// Density (kg/m³).
    #[arg(long, default_value_t = 1095.0, allow_negative_numbers = true)]
    density: f64,
    #[arg(long, default_value_t = 0.6, allow_negative_numbers = true)]
    friction: f64,
    #[arg(long, default_value_t = 0.75, allow_negative_numbers = true)]
    restitution: f64,
    #[arg(long, value_enum, default_value_t = DampingArg::Restitution)]
    damping: DampingArg,
    /// Stiffness in the seed formula's √(m k).
    #[arg(long, value_enum, default_value_t = StiffnessArg::Tangent)]
    damping_stiffness: StiffnessArg,
    /// Time steps per Hertz contact duration at the normal approach speed.
    #[arg(long, default_value_t = 200.0, allow_negative_numbers = true)]
    steps_per_contact: f64,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> bagnold::Result<()> {
    let damping = match a.damping {
        DampingArg::Restitution => Damping::Restitution,
        DampingArg::SeedFormula => Damping::SeedFormula {
            stiffness: match a.damping_stiffness {
                StiffnessArg::Tangent => DampingStiffness::Tangent,
                StiffnessArg::Secant => DampingStiffness::Secant,
            },
        },
    };
    let imp = Impact {
        diameter_m: a.diameter,
        diameter2_m: if a.wall {
            None
        } else {
            Some(a.diameter2.unwrap_or(a.diameter))
        },
        speed_m_per_s: a.speed,
        angle_deg: a.angle_deg,
        spin_rad_per_s: a.spin,
        material: Material {
            young_pa: a.young,
            poisson: a.poisson,
            density_kg_m3: a.density,
            friction: a.friction,
            restitution: a.restitution,
            damping,
            rigid: false,
        },
        steps_per_contact: a.steps_per_contact,
    };
    let r = simulate(&imp)?;
    if a.json {
        println!(
            "{}",
            serde_json::to_string(&r).map_err(|e| bagnold::Error::Io(e.to_string()))?
        );
    } else {
        println!("normal restitution      {:.6}", r.normal_restitution);
        println!("tangential restitution  {:.6}", r.tangential_restitution);
        println!(
            "rebound spin            {:.6e} rad/s",
            r.rebound_spin_rad_per_s
        );
        println!("contact duration        {:.6e} s", r.contact_duration_s);
        println!("max overlap             {:.6e} m", r.max_overlap_m);
        println!("max normal force        {:.6e} N", r.max_normal_force_n);
        println!("rebound angle           {:.3} deg", r.rebound_angle_deg);
        println!(
            "time step               {:.6e} s ({} steps)",
            r.dt_s, r.steps
        );
    }
    Ok(())
}
