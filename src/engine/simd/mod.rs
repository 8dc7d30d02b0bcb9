//! Which SIMD code runs, chosen at run time: the AVX-512 or AVX2 lane types when the CPU
//! has them, else the baseline one, so a build for any x86-64 (the C library, the Python
//! wheel, a program that embeds the crate) runs the widest kernels the machine offers.
//!
//! Three lane types implement [`Real`] with the same 8 lanes and the same IEEE-exact
//! operations, so every path gives the bits of the scalar reference (`tests/simd_parity.rs`,
//! `tests/simd_paths.rs`):
//! - [`SimdPath::Avx512`]: `avx512::F64x8`, one `__m512d` (hardware gathers, mask registers);
//! - [`SimdPath::Avx2`]: `avx2::F64x8`, two `__m256d`;
//! - [`SimdPath::Baseline`]: `wide::f64x8` (`SimdReal`) as the build compiled it (SSE2 in a
//!   baseline x86-64 build; in a `target-cpu=native` build, whatever the build machine has).
//!
//! **Why stamped kernels.** `wide` picks its instructions with `cfg(target_feature)` at
//! compile time, so wide code inside a `#[target_feature]` function stays what the build
//! targeted. The lane types here call `std::arch` intrinsics instead, and each pass's
//! inner loop (a range of pairs or particles: the part inside the rayon closures) is a
//! [`Kernel`], whose `run` is `#[inline(always)]` down to every lane operation; [`Real::launch`]
//! calls it from a function compiled with the path's target features, so the whole loop
//! is compiled for that path (checked with `objdump -d`: zmm instructions in
//! `launch_avx512`, ymm in `launch_avx2`, no out-of-line intrinsic calls). Lane values
//! must not pass through closures inside a kernel: a closure is a function of its own,
//! compiled without the launcher's features, and its intrinsics stay calls.
//!
//! Launched: the filter, the force pass, the neighbour build and the rebuild test. Not
//! launched (compiled for the build's target): integration, the scatter, the energy sums,
//! walls and measurements, scalar code that a portable build runs as baseline x86-64 —
//! the few per cent it costs are in docs/performance.md.
//!
//! **Choice.** [`SimdPath::selected`]: the environment variable `BAGNOLD_SIMD`
//! (`avx512`, `avx2` or `baseline`) if set, else the widest the CPU has, read once per
//! process; a simulation can be set to another available path
//! (`Simulation::set_simd_path`), and `SimConfig::simd = false` runs the scalar reference.

use std::sync::OnceLock;

use crate::engine::real::Real;
use crate::error::{Error, Result};

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2;
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512;

/// A pass's inner loop, generic over the lane type: what [`Real::launch`] runs under the
/// path's target features. Implementations mark `run` `#[inline(always)]` and reach their
/// lane operations only through `#[inline(always)]` functions, so the whole loop is
/// compiled inside the launching function.
pub trait Kernel {
    /// What the loop returns.
    type Out;
    /// The loop with lane type `L`.
    fn run<L: Real>(self) -> Self::Out;
}

/// The SIMD code a simulation runs (the scalar reference is `SimConfig::simd = false`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum SimdPath {
    /// `wide::f64x8` as compiled for the build's target (any x86-64 in a portable build).
    Baseline,
    /// Two 256-bit halves (AVX2, with FMA, BMI1/2, LZCNT, POPCNT present; FMA unused).
    Avx2,
    /// One 512-bit register (AVX-512 F, VL, DQ, BW, CD, on top of the AVX2 set).
    Avx512,
}

impl SimdPath {
    /// Every path, narrowest first.
    pub const ALL: [SimdPath; 3] = [SimdPath::Baseline, SimdPath::Avx2, SimdPath::Avx512];

    /// The name `BAGNOLD_SIMD` and `bagnold bench` use.
    pub fn name(self) -> &'static str {
        match self {
            SimdPath::Baseline => "baseline",
            SimdPath::Avx2 => "avx2",
            SimdPath::Avx512 => "avx512",
        }
    }

    /// The path named `s` (`avx512`, `avx2`, `baseline`).
    pub fn parse(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| Error::invalid("SIMD path", s, "avx512, avx2 or baseline"))
    }

    /// Whether this CPU can run the path (detected once per process).
    pub fn available(self) -> bool {
        static FOUND: OnceLock<[bool; 3]> = OnceLock::new();
        let found = FOUND.get_or_init(|| {
            #[cfg(target_arch = "x86_64")]
            {
                // The features the launchers below enable, every one checked.
                let avx2 = is_x86_feature_detected!("avx")
                    && is_x86_feature_detected!("avx2")
                    && is_x86_feature_detected!("fma")
                    && is_x86_feature_detected!("bmi1")
                    && is_x86_feature_detected!("bmi2")
                    && is_x86_feature_detected!("lzcnt")
                    && is_x86_feature_detected!("popcnt");
                let avx512 = avx2
                    && is_x86_feature_detected!("avx512f")
                    && is_x86_feature_detected!("avx512vl")
                    && is_x86_feature_detected!("avx512dq")
                    && is_x86_feature_detected!("avx512bw")
                    && is_x86_feature_detected!("avx512cd");
                [true, avx2, avx512]
            }
            #[cfg(not(target_arch = "x86_64"))]
            {
                [true, false, false]
            }
        });
        found[self as usize]
    }

    /// The widest path this CPU can run.
    pub fn best() -> Self {
        Self::ALL
            .into_iter()
            .rev()
            .find(|p| p.available())
            .unwrap_or(SimdPath::Baseline)
    }

    /// The process's path: `BAGNOLD_SIMD` if set (an error if it names no path or one
    /// this CPU cannot run), else [`Self::best`]. Read once per process.
    pub fn selected() -> Result<Self> {
        // The error as (value, what is allowed), rebuilt for each caller.
        type Chosen = std::result::Result<SimdPath, (String, String)>;
        static SELECTED: OnceLock<Chosen> = OnceLock::new();
        let chosen = SELECTED.get_or_init(|| match std::env::var("BAGNOLD_SIMD") {
            Err(_) => Ok(Self::best()),
            Ok(s) => match Self::parse(&s) {
                Err(_) => Err((s, "avx512, avx2 or baseline".into())),
                Ok(p) if p.available() => Ok(p),
                Ok(_) => Err((s, format!("a path this CPU runs: {}", Self::runnable()))),
            },
        });
        chosen
            .clone()
            .map_err(|(value, allowed)| Error::invalid("BAGNOLD_SIMD", value, &allowed))
    }

    /// The paths this CPU runs, by name, comma-separated.
    fn runnable() -> String {
        let can: Vec<&str> = Self::ALL
            .into_iter()
            .filter(|p| p.available())
            .map(Self::name)
            .collect();
        can.join(", ")
    }

    /// The path if this CPU can run it, else an error naming it and what can run.
    pub fn check(self) -> Result<Self> {
        if self.available() {
            Ok(self)
        } else {
            Err(Error::invalid(
                "SIMD path",
                self.name(),
                &format!("a path this CPU runs: {}", Self::runnable()),
            ))
        }
    }
}

/// The widest instruction set the build itself was compiled for (what the code outside the
/// launched kernels, and the baseline path's `wide` lanes, use): `avx512`, `avx2` or
/// `baseline`.
pub fn build_target() -> &'static str {
    if cfg!(target_feature = "avx512f") {
        "avx512"
    } else if cfg!(target_feature = "avx2") {
        "avx2"
    } else {
        "baseline"
    }
}

impl Default for SimdPath {
    /// [`Self::selected`], or [`Self::best`] if `BAGNOLD_SIMD` is invalid (a simulation's
    /// constructor reports that error; this default serves a resumed checkpoint).
    fn default() -> Self {
        Self::selected().unwrap_or_else(|_| Self::best())
    }
}

impl std::fmt::Display for SimdPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Run `$body` with the lane type `$L` of the scalar reference (`simd == false`) or of
/// `path`: the one place a simulation chooses its kernels.
macro_rules! with_lanes {
    ($simd:expr, $path:expr, $L:ident => $body:expr) => {{
        use $crate::engine::simd::SimdPath;
        match ($simd, $path) {
            (false, _) => {
                type $L = f64;
                $body
            }
            #[cfg(target_arch = "x86_64")]
            (true, SimdPath::Avx512) => {
                type $L = $crate::engine::simd::avx512::F64x8;
                $body
            }
            #[cfg(target_arch = "x86_64")]
            (true, SimdPath::Avx2) => {
                type $L = $crate::engine::simd::avx2::F64x8;
                $body
            }
            (true, _) => {
                type $L = $crate::engine::real::SimdReal;
                $body
            }
        }
    }};
}
pub(crate) use with_lanes;

/// `k` under the AVX-512 path's target features.
///
/// # Safety
/// The CPU must have them ([`SimdPath::Avx512`] available).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx512cd")]
pub(crate) unsafe fn launch_avx512<K: Kernel>(k: K) -> K::Out {
    k.run::<avx512::F64x8>()
}

/// `k` under the AVX2 path's target features.
///
/// # Safety
/// The CPU must have them ([`SimdPath::Avx2`] available).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
pub(crate) unsafe fn launch_avx2<K: Kernel>(k: K) -> K::Out {
    k.run::<avx2::F64x8>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::real::{SimdReal, LANES};

    #[test]
    fn names_round_trip_and_bad_names_are_refused() {
        for p in SimdPath::ALL {
            assert_eq!(SimdPath::parse(p.name()).unwrap(), p);
        }
        let e = SimdPath::parse("sse9").unwrap_err().to_string();
        assert!(
            e.contains("sse9") && e.contains("avx512, avx2 or baseline"),
            "{e}"
        );
        assert!(SimdPath::Baseline.available());
        assert!(SimdPath::best().available());
    }

    /// Every operation of [`Real`] on lanes `a` and `b`, as bits, lane by lane.
    struct Ops {
        a: [f64; LANES],
        b: [f64; LANES],
    }

    impl Kernel for Ops {
        type Out = Vec<[u64; LANES]>;
        #[inline(always)]
        fn run<L: Real>(self) -> Self::Out {
            let mut out = Vec::new();
            for k in (0..LANES).step_by(L::WIDTH) {
                let (a, b) = (L::load(&self.a, k), L::load(&self.b, k));
                let mask = |m: L::Mask| L::select(m, L::splat(1.0), L::splat(0.0));
                let all = [
                    a + b,
                    a - b,
                    a * b,
                    a / b,
                    -a,
                    a.sqrt(),
                    a.round(),
                    a.max(b),
                    a.min(b),
                    mask(a.gt(b)),
                    mask(a.lt(b)),
                    mask(L::and(a.gt(b), b.lt(L::splat(0.0)))),
                    mask(L::not(a.lt(b))),
                    L::splat(f64::from(L::bitmask(a.gt(b)))),
                    L::gather(&self.b, &[7, 0, 3, 3, 6, 1, 5, 2][k..k + L::WIDTH]),
                ];
                // Records of four from both inputs, gathered four columns at once.
                let rec: [[f64; 4]; LANES] = std::array::from_fn(|m| {
                    [
                        self.a[m],
                        self.b[m],
                        self.a[LANES - 1 - m],
                        self.b[(m + 3) % LANES],
                    ]
                });
                let [r0, r1, r2, r3] = L::gather4(&rec, &[6, 2, 2, 7, 0, 5, 1, 4][k..k + L::WIDTH]);
                let all: Vec<L> = all.into_iter().chain([r0, r1, r2, r3]).collect();
                out.resize(all.len(), [0; LANES]);
                for (o, v) in out.iter_mut().zip(all) {
                    for l in 0..L::WIDTH {
                        o[k + l] = v.lane(l).to_bits();
                    }
                }
            }
            out
        }
    }

    /// Values that probe rounding (ties, the largest below ½, beyond 2⁵², ±0, ±∞, NaN)
    /// and ordinary ones, in every lane position.
    fn probes() -> Vec<f64> {
        let mut v = vec![
            0.5,
            -0.5,
            1.5,
            2.5,
            -2.5,
            0.49999999999999994,
            -0.49999999999999994,
            4503599627370495.5,
            -4503599627370495.5,
            4503599627370497.0,
            9007199254740993.0,
            1e300,
            -1e300,
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MIN_POSITIVE,
            -5e-324,
            0.7,
            -0.3,
            3.0,
            -7.5,
        ];
        let mut x = 0x9e3779b97f4a7c15u64;
        for _ in 0..200 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            // Random magnitudes from 1e-3 to 1e3, both signs, and halves.
            let u = (x >> 11) as f64 / (1u64 << 53) as f64;
            let m = 10f64.powf(6.0 * u - 3.0) * if x & 1 == 0 { 1.0 } else { -1.0 };
            v.push(if x & 2 == 0 {
                m
            } else {
                (m * 2.0).round() / 2.0
            });
        }
        v
    }

    /// A mask as lanes of 1 or 0 is per-lane on every type; a bitmask is per block, so
    /// its lanes are compared after splitting the block's bits.
    fn per_lane_bitmask(out: &mut [[u64; LANES]], width: usize) {
        let row = &mut out[13];
        for k in (0..LANES).step_by(width) {
            let bits = f64::from_bits(row[k]) as u32;
            for l in 0..width {
                row[k + l] = (bits >> l & 1) as u64;
            }
        }
    }

    #[test]
    fn every_lane_type_gives_the_scalar_bits() {
        let v = probes();
        let mut checked = 0;
        for (s, t) in (0..v.len()).zip((0..v.len()).rev()) {
            let a: [f64; LANES] = std::array::from_fn(|l| v[(s + l) % v.len()]);
            let b: [f64; LANES] = std::array::from_fn(|l| v[(t + 3 * l) % v.len()]);
            let mut scalar = f64::launch(Ops { a, b });
            per_lane_bitmask(&mut scalar, 1);
            let mut plain = SimdReal::launch(Ops { a, b });
            per_lane_bitmask(&mut plain, LANES);
            assert_eq!(plain, scalar, "baseline, a = {a:?}, b = {b:?}");
            #[cfg(target_arch = "x86_64")]
            {
                if SimdPath::Avx2.available() {
                    let mut x = avx2::F64x8::launch(Ops { a, b });
                    per_lane_bitmask(&mut x, LANES);
                    assert_eq!(x, scalar, "avx2, a = {a:?}, b = {b:?}");
                    checked += 1;
                }
                if SimdPath::Avx512.available() {
                    let mut x = avx512::F64x8::launch(Ops { a, b });
                    per_lane_bitmask(&mut x, LANES);
                    assert_eq!(x, scalar, "avx512, a = {a:?}, b = {b:?}");
                    checked += 1;
                }
            }
        }
        eprintln!("{checked} blocks checked on the AVX paths");
    }
}
