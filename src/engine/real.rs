//! The arithmetic the contact law is written in: one trait, [`Real`], for a single `f64`
//! and for a lane of [`LANES`] of them ([`SimdReal`]), so the scalar reference and the
//! SIMD kernel evaluate one formula (`contact::hertz_mindlin::law`).
//!
//! Only IEEE-exact operations are offered (+ − × ÷ √, compares, selects; no fused
//! multiply–add, no approximate reciprocal), and `min`/`max` are defined as a compare and a
//! select on both types, so a lane computes bit for bit what the scalar path computes for
//! the same pair. (`f64::max` and `wide`'s `max` differ on ±0 ties and NaN; a select on
//! `>` is the same on both.) Rust never contracts `a * b + c` into an FMA on its own,
//! whatever the target features, so the order written is the order evaluated.
//!
//! Two more lane types, over `std::arch` for AVX-512 and AVX2, live in
//! [`crate::engine::simd`], which chooses among them at run time.

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

use wide::{f32x8, f64x8};

use crate::engine::simd::Kernel;

/// The lane type of the SIMD kernels: 8 × f64 (one AVX-512 register; `wide` runs it as
/// two 256-bit halves on CPUs without AVX-512, with the same results).
pub type SimdReal = f64x8;

/// Lanes of [`SimdReal`]; the kernels' gathers, tails and padding follow from it.
pub const LANES: usize = 8;

/// A real number, or a lane of them, with the operations the contact law uses.
pub trait Real:
    Copy
    + Debug
    + Default
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The result of a comparison: `bool`, or a lane mask.
    type Mask: Copy + Debug + Default + PartialEq;

    /// The same lanes in f32 arithmetic: what `time.precision = "mixed"` evaluates the
    /// pair law in ([`F32`] for `f64`, 8 × f32 in one register for the 8-lane types).
    /// The f32 types are their own.
    type Narrow: Real;

    /// Lanes in one value: 1 for `f64`, [`LANES`] for [`SimdReal`]. The kernels process
    /// their items in blocks of this many, so one generic loop is both the scalar
    /// reference (`f64`) and the SIMD path (`SimdReal`, with an `f64` tail).
    const WIDTH: usize;

    /// Run `k` with this lane type, inside a function compiled with the CPU features the
    /// type needs (see [`crate::engine::simd`]); the plain types run it where they are.
    /// Every pass calls its inner loop through this, inside its parallel tasks.
    #[inline(always)]
    fn launch<K: Kernel>(k: K) -> K::Out {
        k.run::<Self>()
    }

    /// Lane `l` is `col[idx[l]]` (`idx.len() == WIDTH`); see [`gather`].
    fn gather(col: &[f64], idx: &[u32]) -> Self;
    /// Component `k` of lane `l` is `rec[idx[l]][k]`: four columns gathered from records
    /// of four (e.g. x, y, z, r), the same values as four [`Self::gather`]s.
    #[inline(always)]
    fn gather4(rec: &[[f64; 4]], idx: &[u32]) -> [Self; 4] {
        std::array::from_fn(|k| Self::from_fn(|l| rec[idx[l] as usize][k]))
    }
    /// Lane `l` is `col[at + l]`.
    fn load(col: &[f64], at: usize) -> Self;
    /// Lane `l` is `f(l)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// Lane `l` as an `f64`.
    fn lane(self, l: usize) -> f64;
    /// Bit `l` set where lane `l` of `m` is true.
    fn bitmask(m: Self::Mask) -> u32;
    /// Write this value into `dst` from lane `l` on (`l + WIDTH <= LANES`).
    fn store_into(self, dst: &mut SimdReal, l: usize);

    /// Each lane rounded to the nearest f32 (ties to even, as `as f32`).
    fn narrow(self) -> Self::Narrow;
    /// Each lane of `x` as an f64 (exact).
    fn widen(x: Self::Narrow) -> Self;

    fn splat(x: f64) -> Self;
    fn sqrt(self) -> Self;
    /// Round half away from zero (as `f64::round`).
    fn round(self) -> Self;
    fn gt(self, rhs: Self) -> Self::Mask;
    fn lt(self, rhs: Self) -> Self::Mask;
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn not(a: Self::Mask) -> Self::Mask;
    /// `if m { a } else { b }`, lane-wise.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;

    /// The larger of the two, `rhs` on ties: the same bits on both types.
    #[inline(always)]
    fn max(self, rhs: Self) -> Self {
        Self::select(self.gt(rhs), self, rhs)
    }

    /// The smaller of the two, `rhs` on ties: the same bits on both types.
    #[inline(always)]
    fn min(self, rhs: Self) -> Self {
        Self::select(self.lt(rhs), self, rhs)
    }
}

impl Real for f64 {
    type Mask = bool;
    type Narrow = F32;
    const WIDTH: usize = 1;

    #[inline(always)]
    fn narrow(self) -> F32 {
        F32(self as f32)
    }
    #[inline(always)]
    fn widen(x: F32) -> Self {
        f64::from(x.0)
    }

    #[inline(always)]
    fn gather(col: &[f64], idx: &[u32]) -> Self {
        col[idx[0] as usize]
    }
    #[inline(always)]
    fn load(col: &[f64], at: usize) -> Self {
        col[at]
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn lane(self, _l: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn bitmask(m: bool) -> u32 {
        m as u32
    }
    #[inline(always)]
    fn store_into(self, dst: &mut SimdReal, l: usize) {
        dst.as_mut_array()[l] = self;
    }

    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn round(self) -> Self {
        f64::round(self)
    }
    #[inline(always)]
    fn gt(self, rhs: Self) -> bool {
        self > rhs
    }
    #[inline(always)]
    fn lt(self, rhs: Self) -> bool {
        self < rhs
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a && b
    }
    #[inline(always)]
    fn not(a: bool) -> bool {
        !a
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
}

impl Real for f64x8 {
    /// All-ones lanes for true, as `wide`'s compares return.
    type Mask = f64x8;
    type Narrow = f32x8;
    const WIDTH: usize = LANES;

    #[inline(always)]
    fn narrow(self) -> f32x8 {
        let a = self.to_array();
        f32x8::from(std::array::from_fn::<f32, LANES, _>(|l| a[l] as f32))
    }
    #[inline(always)]
    fn widen(x: f32x8) -> Self {
        let a = x.to_array();
        f64x8::from(std::array::from_fn::<f64, LANES, _>(|l| f64::from(a[l])))
    }

    #[inline(always)]
    fn gather(col: &[f64], idx: &[u32]) -> Self {
        gather(col, idx.try_into().expect("one index per lane"))
    }
    #[inline(always)]
    fn load(col: &[f64], at: usize) -> Self {
        f64x8::from(<[f64; LANES]>::try_from(&col[at..at + LANES]).expect("lanes"))
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        f64x8::from(std::array::from_fn::<f64, LANES, _>(f))
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.as_array()[l]
    }
    #[inline(always)]
    fn bitmask(m: Self) -> u32 {
        m.to_bitmask()
    }
    #[inline(always)]
    fn store_into(self, dst: &mut SimdReal, l: usize) {
        debug_assert_eq!(l, 0, "a whole block starts at lane 0");
        *dst = self;
    }

    #[inline(always)]
    fn splat(x: f64) -> Self {
        f64x8::splat(x)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64x8::sqrt(self)
    }
    #[inline(always)]
    fn round(self) -> Self {
        f64x8::round(self)
    }
    #[inline(always)]
    fn gt(self, rhs: Self) -> Self {
        self.simd_gt(rhs)
    }
    #[inline(always)]
    fn lt(self, rhs: Self) -> Self {
        self.simd_lt(rhs)
    }
    #[inline(always)]
    fn and(a: Self, b: Self) -> Self {
        a & b
    }
    #[inline(always)]
    fn not(a: Self) -> Self {
        !a
    }
    #[inline(always)]
    fn select(m: Self, a: Self, b: Self) -> Self {
        m.select(a, b)
    }
}

/// One f32, the scalar reference of the `mixed` precision's law (as `f64` is of the f64
/// lanes): the same IEEE operations in the same order as [`f32x8`] and the AVX lanes, so
/// the lanes give its bits. It reads and writes f64 (rounded to nearest on the way in,
/// exact on the way out).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct F32(pub f32);

macro_rules! f32_binary {
    ($Op:ident, $op:ident) => {
        impl $Op for F32 {
            type Output = F32;
            #[inline(always)]
            fn $op(self, rhs: F32) -> F32 {
                F32(self.0.$op(rhs.0))
            }
        }
    };
}
f32_binary!(Add, add);
f32_binary!(Sub, sub);
f32_binary!(Mul, mul);
f32_binary!(Div, div);

impl Neg for F32 {
    type Output = F32;
    #[inline(always)]
    fn neg(self) -> F32 {
        F32(-self.0)
    }
}

impl Real for F32 {
    type Mask = bool;
    type Narrow = F32;
    const WIDTH: usize = 1;

    #[inline(always)]
    fn narrow(self) -> F32 {
        self
    }
    #[inline(always)]
    fn widen(x: F32) -> Self {
        x
    }
    #[inline(always)]
    fn gather(col: &[f64], idx: &[u32]) -> Self {
        F32(col[idx[0] as usize] as f32)
    }
    #[inline(always)]
    fn load(col: &[f64], at: usize) -> Self {
        F32(col[at] as f32)
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        F32(f(0) as f32)
    }
    #[inline(always)]
    fn lane(self, _l: usize) -> f64 {
        f64::from(self.0)
    }
    #[inline(always)]
    fn bitmask(m: bool) -> u32 {
        m as u32
    }
    #[inline(always)]
    fn store_into(self, dst: &mut SimdReal, l: usize) {
        dst.as_mut_array()[l] = f64::from(self.0);
    }
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F32(x as f32)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F32(self.0.sqrt())
    }
    #[inline(always)]
    fn round(self) -> Self {
        F32(self.0.round())
    }
    #[inline(always)]
    fn gt(self, rhs: Self) -> bool {
        self.0 > rhs.0
    }
    #[inline(always)]
    fn lt(self, rhs: Self) -> bool {
        self.0 < rhs.0
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a && b
    }
    #[inline(always)]
    fn not(a: bool) -> bool {
        !a
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
}

/// 8 × f32 as `wide` compiles it for the build's target: the baseline path's narrow lanes.
impl Real for f32x8 {
    type Mask = f32x8;
    type Narrow = f32x8;
    const WIDTH: usize = LANES;

    #[inline(always)]
    fn narrow(self) -> f32x8 {
        self
    }
    #[inline(always)]
    fn widen(x: f32x8) -> Self {
        x
    }
    #[inline(always)]
    fn gather(col: &[f64], idx: &[u32]) -> Self {
        f32x8::from(std::array::from_fn::<f32, LANES, _>(|l| {
            col[idx[l] as usize] as f32
        }))
    }
    #[inline(always)]
    fn load(col: &[f64], at: usize) -> Self {
        let c = &col[at..at + LANES];
        f32x8::from(std::array::from_fn::<f32, LANES, _>(|l| c[l] as f32))
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f32x8::from(std::array::from_fn::<f32, LANES, _>(|l| f(l) as f32))
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        f64::from(self.to_array()[l])
    }
    #[inline(always)]
    fn bitmask(m: Self) -> u32 {
        m.to_bitmask()
    }
    #[inline(always)]
    fn store_into(self, dst: &mut SimdReal, l: usize) {
        debug_assert_eq!(l, 0, "a whole block starts at lane 0");
        *dst = f64x8::widen(self);
    }
    #[inline(always)]
    fn splat(x: f64) -> Self {
        f32x8::splat(x as f32)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32x8::sqrt(self)
    }
    #[inline(always)]
    fn round(self) -> Self {
        f32x8::round(self)
    }
    #[inline(always)]
    fn gt(self, rhs: Self) -> Self {
        self.simd_gt(rhs)
    }
    #[inline(always)]
    fn lt(self, rhs: Self) -> Self {
        self.simd_lt(rhs)
    }
    #[inline(always)]
    fn and(a: Self, b: Self) -> Self {
        a & b
    }
    #[inline(always)]
    fn not(a: Self) -> Self {
        !a
    }
    #[inline(always)]
    fn select(m: Self, a: Self, b: Self) -> Self {
        m.select(a, b)
    }
}

/// Lane `l` is `col[idx[l]]`: the kernels' one way to load a lane from a column by index.
///
/// With AVX-512 (F and VL) this is one hardware gather, behind a bounds check of all
/// lanes at once; elsewhere, scalar loads into lanes. Both give exactly the loaded values.
/// Panics if an index is out of bounds, as slice indexing would.
#[inline(always)]
pub fn gather(col: &[f64], idx: &[u32; LANES]) -> SimdReal {
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx512f",
        target_feature = "avx512vl"
    ))]
    {
        use std::arch::x86_64::*;
        // Indices are read as signed 32-bit by the gather: a bound ≤ i32::MAX also keeps
        // every lane non-negative.
        let bound = col.len().min(i32::MAX as usize) as i32;
        let mut out = [0.0f64; LANES];
        // SAFETY: the unaligned load reads the 8 u32 of `idx`; the compare proves every
        // index < bound ≤ col.len() (unsigned), so the gather reads only inside `col`;
        // the store writes the 8 f64 of `out`. The CPU features are enabled at compile
        // time (cfg above).
        unsafe {
            let vi = _mm256_loadu_si256(idx.as_ptr() as *const __m256i);
            let outside = _mm256_cmpge_epu32_mask(vi, _mm256_set1_epi32(bound));
            assert!(outside == 0, "gather index out of bounds");
            let g = _mm512_i32gather_pd::<8>(vi, col.as_ptr());
            _mm512_storeu_pd(out.as_mut_ptr(), g);
        }
        SimdReal::from(out)
    }
    #[cfg(not(all(
        target_arch = "x86_64",
        target_feature = "avx512f",
        target_feature = "avx512vl"
    )))]
    {
        SimdReal::from(std::array::from_fn::<f64, LANES, _>(|l| {
            col[idx[l] as usize]
        }))
    }
}

/// Three components of a vector, each a [`Real`].
pub type V3<R> = [R; 3];

#[inline(always)]
pub fn dot<R: Real>(a: V3<R>, b: V3<R>) -> R {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
pub fn cross<R: Real>(a: V3<R>, b: V3<R>) -> V3<R> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
pub fn scale<R: Real>(a: V3<R>, s: R) -> V3<R> {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline(always)]
pub fn add<R: Real>(a: V3<R>, b: V3<R>) -> V3<R> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline(always)]
pub fn sub<R: Real>(a: V3<R>, b: V3<R>) -> V3<R> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
pub fn norm<R: Real>(a: V3<R>) -> R {
    dot(a, a).sqrt()
}

/// `if m { a } else { b }` per component.
#[inline(always)]
pub fn select3<R: Real>(m: R::Mask, a: V3<R>, b: V3<R>) -> V3<R> {
    [
        R::select(m, a[0], b[0]),
        R::select(m, a[1], b[1]),
        R::select(m, a[2], b[2]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The select-based min/max agree across the two types on ties of signed zeros and on
    /// NaN, where `f64::max` and `wide`'s `max` need not.
    #[test]
    fn min_max_agree_lane_for_lane() {
        let a = [0.0, -0.0, 1.0, f64::NAN, 2.0, -3.0, 0.0, f64::INFINITY];
        let b = [-0.0, 0.0, f64::NAN, 1.0, 2.0, -4.0, 5.0, 1.0];
        let (va, vb) = (f64x8::from(a), f64x8::from(b));
        let (mx, mn) = (Real::max(va, vb).to_array(), Real::min(va, vb).to_array());
        for l in 0..LANES {
            assert_eq!(
                mx[l].to_bits(),
                Real::max(a[l], b[l]).to_bits(),
                "max lane {l}"
            );
            assert_eq!(
                mn[l].to_bits(),
                Real::min(a[l], b[l]).to_bits(),
                "min lane {l}"
            );
        }
    }

    #[test]
    fn gather_loads_the_indexed_values() {
        let col: Vec<f64> = (0..40).map(|x| x as f64 * 0.5 - 3.0).collect();
        let idx = [39, 0, 7, 7, 12, 1, 38, 20];
        let g = gather(&col, &idx).to_array();
        for l in 0..LANES {
            assert_eq!(g[l].to_bits(), col[idx[l] as usize].to_bits());
        }
    }

    #[test]
    #[should_panic]
    fn gather_out_of_bounds_panics() {
        let col = vec![1.0; 8];
        gather(&col, &[0, 1, 2, 3, 4, 5, 6, 8]);
    }

    #[test]
    fn round_agrees_lane_for_lane() {
        let a = [0.5, -0.5, 1.5, 2.5, 0.49999999999999994, -2.5, 1e300, -0.0];
        let r = Real::round(f64x8::from(a)).to_array();
        for l in 0..LANES {
            assert_eq!(r[l].to_bits(), a[l].round().to_bits(), "lane {l}");
        }
    }
}
