//! What two threads can gain on this machine, apart from bagnold: the speed-up of the same
//! work split over two threads against one, for work bound by arithmetic and for a pass
//! shaped like the step's kick and drift over the columns of a scene (bound by memory once
//! the columns outgrow the caches). It bounds what two threads can give the step's passes.
//!
//!   cargo run --release --example two_cores [REPS]      (default 5; prints medians)
//!
//! Arithmetic: 8 (latency-bound) or 64 (throughput-bound) independent chains of
//! x = x·a + b per thread, nothing from memory; two hardware threads of one core would
//! share the second's units, two cores would not.
//! Columns: v += f·w·s, then x += v·dt, on three components of n particles (10 columns,
//! 80 n bytes); n = 912 (in L2) swept 20 000 times and n = 100 320 (8 MB, tiled-100k's
//! size) 200 times. Two threads each sweep half the particles, held in columns that thread
//! allocated (its own malloc arena, so no cache line is shared with the other half).

use std::hint::black_box;
use std::time::Instant;

/// `C` independent chains of x = x·a + b (the compiler keeps them in vector registers):
/// 8 chains wait on their latency, 64 keep the core's floating-point units busy.
fn arithmetic<const C: usize>(iters: u64) -> f64 {
    let mut x: [f64; C] = std::array::from_fn(|k| 1.0 + 0.01 * k as f64);
    let (a, b) = (black_box(0.999_999), black_box(1e-7));
    for _ in 0..iters {
        for v in &mut x {
            *v = *v * a + b;
        }
    }
    x.iter().sum()
}

/// One of the arithmetic cases: iterations → a value to keep.
type Chains = fn(u64) -> f64;

struct Cols {
    x: [Vec<f64>; 3],
    v: [Vec<f64>; 3],
    f: [Vec<f64>; 3],
    w: Vec<f64>,
}

impl Cols {
    fn new(n: usize) -> Self {
        let col = |k: usize| (0..n).map(|i| ((i * 7 + k) % 13) as f64 * 0.1).collect();
        Cols {
            x: [col(0), col(1), col(2)],
            v: [col(3), col(4), col(5)],
            f: [col(6), col(7), col(8)],
            w: col(9),
        }
    }
}

/// One sweep of the kick and drift over all of `c`'s particles.
fn sweep(c: &mut Cols) {
    let (s, dt) = (black_box(1e-6), black_box(1e-6));
    for k in 0..3 {
        let (x, v, f) = (&mut c.x[k], &mut c.v[k], &c.f[k]);
        for (((xi, vi), fi), wi) in x.iter_mut().zip(v.iter_mut()).zip(f).zip(&c.w) {
            *vi += fi * wi * s;
            *xi += *vi * dt;
        }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time(mut f: impl FnMut()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64()
}

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("REPS: a whole number"))
        .unwrap_or(5);
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("thread pool")
    };
    let (one, two) = (pool(1), pool(2));
    println!("case                     one thread   two threads   speed-up (medians of {reps}, alternated)");
    // Arithmetic: the same total work, all on one thread or half on each of two.
    let cases: [(&str, Chains, u64); 2] = [
        ("arithmetic, latency", arithmetic::<8>, 200_000_000),
        ("arithmetic, throughput", arithmetic::<64>, 25_000_000),
    ];
    for (name, run, iters) in cases {
        let (mut t1, mut t2) = (Vec::new(), Vec::new());
        for _ in 0..reps {
            t1.push(time(|| {
                one.install(|| black_box(run(iters)));
            }));
            t2.push(time(|| {
                two.install(|| {
                    rayon::join(|| black_box(run(iters / 2)), || black_box(run(iters / 2)));
                })
            }));
        }
        let (a, b) = (median(t1), median(t2));
        println!("{name:<24} {a:>8.3} s   {b:>8.3} s     {:.2}x", a / b);
    }
    for (n, sweeps) in [(912usize, 20_000usize), (100_320, 200)] {
        let mut c = Cols::new(n);
        let (mut t1, mut t2) = (Vec::new(), Vec::new());
        for _ in 0..reps {
            t1.push(time(|| {
                for _ in 0..sweeps {
                    sweep(&mut c);
                }
            }));
            // Two threads: each sweeps its own half, in columns it allocated itself.
            let (mut lo, mut hi) =
                two.install(|| rayon::join(|| Cols::new(n / 2), || Cols::new(n - n / 2)));
            t2.push(time(|| {
                two.install(|| {
                    rayon::join(
                        || (0..sweeps).for_each(|_| sweep(&mut lo)),
                        || (0..sweeps).for_each(|_| sweep(&mut hi)),
                    )
                });
            }));
            black_box((&lo.x[0][0], &hi.x[0][0]));
        }
        let (a, b) = (median(t1), median(t2));
        let ns = 1e9 * a / (n * sweeps) as f64;
        println!(
            "kick+drift n = {n:>7}   {a:>8.3} s   {b:>8.3} s     {:.2}x   ({ns:.2} ns per particle-sweep on one)",
            a / b
        );
    }
}
