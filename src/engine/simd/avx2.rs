//! The AVX2 lane type: 8 × f64 as two `__m256d`, masks as all-ones lanes of two more.
//!
//! Every operation is `#[inline(always)]` over `std::arch` intrinsics and is only ever
//! run inside [`super::launch_avx2`] (the type is named only by `with_lanes!` for
//! [`super::SimdPath::Avx2`], which is chosen only where the CPU has the features), so
//! the intrinsics are compiled with the features they need.

use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

use super::Kernel;
use crate::engine::real::{Real, SimdReal, LANES};

/// 8 × f64 in two AVX registers: lanes 0–3 and 4–7.
#[derive(Clone, Copy)]
pub struct F64x8([__m256d; 2]);

// SAFETY (for every `unsafe` block in this file): the intrinsics need AVX (and AVX2),
// which the CPU has wherever a value of this type exists (see the module comment); the
// loads and stores touch only the 8 f64 of a checked slice, array or `SimdReal`.

/// `$e` on both halves of `$x` (named `$a` in it), or of `$x` and `$y`: written out, not a
/// closure, so nothing stands between the intrinsics and the launching function.
macro_rules! each {
    ($a:ident in $x:expr => $e:expr) => {{
        let x = $x;
        [
            {
                let $a = x[0];
                unsafe { $e }
            },
            {
                let $a = x[1];
                unsafe { $e }
            },
        ]
    }};
    ($a:ident, $b:ident in $x:expr, $y:expr => $e:expr) => {{
        let (x, y) = ($x, $y);
        [
            {
                let ($a, $b) = (x[0], y[0]);
                unsafe { $e }
            },
            {
                let ($a, $b) = (x[1], y[1]);
                unsafe { $e }
            },
        ]
    }};
}

impl F64x8 {
    #[inline(always)]
    fn to_array(self) -> [f64; LANES] {
        let mut a = [0.0; LANES];
        unsafe {
            _mm256_storeu_pd(a.as_mut_ptr(), self.0[0]);
            _mm256_storeu_pd(a.as_mut_ptr().add(4), self.0[1]);
        }
        a
    }

    #[inline(always)]
    fn load_from(p: &[f64; LANES]) -> Self {
        unsafe {
            Self([
                _mm256_loadu_pd(p.as_ptr()),
                _mm256_loadu_pd(p.as_ptr().add(4)),
            ])
        }
    }
}

impl std::fmt::Debug for F64x8 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.to_array().fmt(f)
    }
}

impl Default for F64x8 {
    #[inline(always)]
    fn default() -> Self {
        Self::splat(0.0)
    }
}

impl PartialEq for F64x8 {
    fn eq(&self, other: &Self) -> bool {
        self.to_array() == other.to_array()
    }
}

macro_rules! binary {
    ($Op:ident, $op:ident, $intr:ident) => {
        impl $Op for F64x8 {
            type Output = Self;
            #[inline(always)]
            fn $op(self, rhs: Self) -> Self {
                Self(each!(a, b in self.0, rhs.0 => $intr(a, b)))
            }
        }
    };
}
binary!(Add, add, _mm256_add_pd);
binary!(Sub, sub, _mm256_sub_pd);
binary!(Mul, mul, _mm256_mul_pd);
binary!(Div, div, _mm256_div_pd);

impl Neg for F64x8 {
    type Output = Self;
    /// The sign bit flipped, as `-x` on an `f64` (not `0 − x`, which differs on ±0).
    #[inline(always)]
    fn neg(self) -> Self {
        Self(each!(a in self.0 => _mm256_xor_pd(a, _mm256_set1_pd(-0.0))))
    }
}

/// A lane mask: all ones where true, as the AVX compares return.
#[derive(Clone, Copy)]
pub struct Mask([__m256d; 2]);

impl Mask {
    #[inline(always)]
    fn bits(self) -> u32 {
        unsafe { (_mm256_movemask_pd(self.0[0]) | _mm256_movemask_pd(self.0[1]) << 4) as u32 }
    }
}

impl std::fmt::Debug for Mask {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:08b}", self.bits())
    }
}

impl Default for Mask {
    #[inline(always)]
    fn default() -> Self {
        Self(unsafe { [_mm256_setzero_pd(); 2] })
    }
}

impl PartialEq for Mask {
    fn eq(&self, other: &Self) -> bool {
        self.bits() == other.bits()
    }
}

impl Real for F64x8 {
    type Mask = Mask;
    const WIDTH: usize = LANES;

    #[inline(always)]
    fn launch<K: Kernel>(k: K) -> K::Out {
        // SAFETY: see the module comment: this type is used only where the CPU has the
        // features `launch_avx2` enables.
        unsafe { super::launch_avx2(k) }
    }

    /// Scalar loads into lanes (bounds-checked as slice indexing).
    #[inline(always)]
    fn gather(col: &[f64], idx: &[u32]) -> Self {
        let idx: &[u32; LANES] = idx.try_into().expect("one index per lane");
        Self::load_from(&std::array::from_fn(|l| col[idx[l] as usize]))
    }
    #[inline(always)]
    fn load(col: &[f64], at: usize) -> Self {
        Self::load_from(col[at..at + LANES].try_into().expect("lanes"))
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self::load_from(&std::array::from_fn(f))
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.to_array()[l]
    }
    #[inline(always)]
    fn bitmask(m: Mask) -> u32 {
        m.bits()
    }
    #[inline(always)]
    fn store_into(self, dst: &mut SimdReal, l: usize) {
        debug_assert_eq!(l, 0, "a whole block starts at lane 0");
        let a: &mut [f64; LANES] = dst.as_mut_array();
        unsafe {
            _mm256_storeu_pd(a.as_mut_ptr(), self.0[0]);
            _mm256_storeu_pd(a.as_mut_ptr().add(4), self.0[1]);
        }
    }

    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self(unsafe { [_mm256_set1_pd(x); 2] })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(each!(a in self.0 => _mm256_sqrt_pd(a)))
    }
    /// Half away from zero, as `f64::round`: t = trunc(x) and x − t (exact), then t moved
    /// one away from zero where |x − t| ≥ ½ (a blend, so t = −0 stays −0 elsewhere).
    /// Integers beyond 2⁵² have x − t = 0; ±∞ gives NaN there, so it stays t = ±∞.
    #[inline(always)]
    fn round(self) -> Self {
        Self(each!(x in self.0 => {
            let t = _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(x);
            let sign = _mm256_set1_pd(-0.0);
            let frac = _mm256_andnot_pd(sign, _mm256_sub_pd(x, t));
            let up = _mm256_cmp_pd::<_CMP_GE_OQ>(frac, _mm256_set1_pd(0.5));
            let one = _mm256_or_pd(_mm256_set1_pd(1.0), _mm256_and_pd(x, sign));
            _mm256_blendv_pd(t, _mm256_add_pd(t, one), up)
        }))
    }
    #[inline(always)]
    fn gt(self, rhs: Self) -> Mask {
        Mask(each!(a, b in self.0, rhs.0 => _mm256_cmp_pd::<_CMP_GT_OQ>(a, b)))
    }
    #[inline(always)]
    fn lt(self, rhs: Self) -> Mask {
        Mask(each!(a, b in self.0, rhs.0 => _mm256_cmp_pd::<_CMP_LT_OQ>(a, b)))
    }
    #[inline(always)]
    fn and(a: Mask, b: Mask) -> Mask {
        Mask(each!(a, b in a.0, b.0 => _mm256_and_pd(a, b)))
    }
    #[inline(always)]
    fn not(a: Mask) -> Mask {
        Mask(each!(a in a.0 => _mm256_xor_pd(a, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)))))
    }
    #[inline(always)]
    fn select(m: Mask, a: Self, b: Self) -> Self {
        // The blend takes its second operand where the mask lane's sign bit is set.
        let (a, b, m) = (a.0, b.0, m.0);
        Self([unsafe { _mm256_blendv_pd(b[0], a[0], m[0]) }, unsafe {
            _mm256_blendv_pd(b[1], a[1], m[1])
        }])
    }
}
