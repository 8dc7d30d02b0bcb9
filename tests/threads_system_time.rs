//! A run inside its own pool spends no system time on one thread.
//!
//! Called from outside any rayon pool, every parallel pass of the step hands its work to
//! the global pool and blocks until it returns (futex waits and wake-ups, yields): a
//! 2 500-particle glass-bead cell spent 4.1 s of system time beside 8.2 s of user time
//! that way (`bagnold run` before it ran inside a pool). `shear::threads::run_in` runs the
//! whole run in a pool of its own, where a pass on one thread runs inline.
//!
//! Contract (Linux, from /proc/self/stat, in clock ticks of 10 ms): over 15 000 steps of
//! that cell (passes parallel from 1 024 items) inside a one-thread pool, system time is at most 3 ticks plus 2 % of the
//! user time (measured: 0 ticks beside 39); the same steps driven from outside any pool
//! spend more than 5 % of their user time in the kernel (measured: 141 ticks beside 93 on
//! the 2-core machine), which shows the measurement sees the hand-offs it guards against.

use bagnold::engine::contact::material::Material;
use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec};
use bagnold::shear::threads::run_in;

/// (user, system) CPU time of this process so far, in clock ticks.
fn cpu_ticks() -> (u64, u64) {
    let stat = std::fs::read_to_string("/proc/self/stat").expect("/proc/self/stat");
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')').expect("comm") + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    (f[11].parse().unwrap(), f[12].parse().unwrap())
}

fn glass_bead_cell() -> ShearCell {
    let mut spec = ShearCellSpec::seed(0.004, 950.0, 1.0);
    spec.material = Material {
        young_pa: 63e9,
        ..Material::seed_polystyrene()
    };
    spec.lx_d = 12.0;
    spec.ly_d = 12.0;
    spec.height_d = 15.0;
    spec.particles = 2500;
    let mut cell = ShearCell::new(&spec).unwrap();
    // The fresh packing is loose (≈ 1.3 listed pairs per particle, below the 4 096 items
    // from which a pass runs in parallel); a lower threshold makes the passes parallel at
    // once, as they are in the compacted cell.
    cell.set_parallel_min(1024);
    cell.run(500).unwrap();
    cell
}

#[test]
#[cfg(target_os = "linux")]
fn one_thread_in_its_own_pool_makes_no_system_calls_to_speak_of() {
    let start = glass_bead_cell();
    let steps = 15_000;
    let measure = |inside: bool| {
        let mut cell = start.clone();
        let (u0, s0) = cpu_ticks();
        if inside {
            run_in(Some(1), 2500, || cell.run(steps)).unwrap();
        } else {
            cell.run(steps).unwrap();
        }
        let (u1, s1) = cpu_ticks();
        (u1 - u0, s1 - s0)
    };
    let (user, sys) = measure(true);
    let (user_out, sys_out) = measure(false);
    println!("inside a pool: user {user} sys {sys} ticks; outside: user {user_out} sys {sys_out}");
    assert!(
        sys as f64 <= 3.0 + 0.02 * user as f64,
        "inside a one-thread pool: {sys} ticks of system time beside {user} of user time"
    );
    assert!(
        sys_out as f64 > 0.05 * user_out as f64,
        "outside any pool: only {sys_out} ticks of system time beside {user_out}: the \
         measurement does not see the hand-offs"
    );
}
