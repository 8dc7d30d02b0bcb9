//! The AVX-512 lane type: 8 × f64 in one `__m512d`, masks in a `__mmask8`.
//!
//! Every operation is `#[inline(always)]` over a `std::arch` intrinsic and is only ever
//! run inside [`super::launch_avx512`] (the type is named only by `with_lanes!` for
//! [`super::SimdPath::Avx512`], which is chosen only where the CPU has the features), so
//! the intrinsics are compiled with the features they need.

use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

use super::Kernel;
use crate::engine::real::{Real, SimdReal, LANES};

/// 8 × f64 in one AVX-512 register.
#[derive(Clone, Copy)]
pub struct F64x8(__m512d);

// SAFETY (for every `unsafe` block in this file): the intrinsics need AVX-512 F/VL/DQ,
// which the CPU has wherever a value of this type exists (see the module comment); the
// loads and stores touch only the 8 f64 of a checked slice, array or `SimdReal`.

impl F64x8 {
    #[inline(always)]
    fn to_array(self) -> [f64; LANES] {
        let mut a = [0.0; LANES];
        unsafe { _mm512_storeu_pd(a.as_mut_ptr(), self.0) };
        a
    }

    #[inline(always)]
    fn from_array(a: [f64; LANES]) -> Self {
        Self(unsafe { _mm512_loadu_pd(a.as_ptr()) })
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
        Self(unsafe { _mm512_setzero_pd() })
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
                Self(unsafe { $intr(self.0, rhs.0) })
            }
        }
    };
}
binary!(Add, add, _mm512_add_pd);
binary!(Sub, sub, _mm512_sub_pd);
binary!(Mul, mul, _mm512_mul_pd);
binary!(Div, div, _mm512_div_pd);

impl Neg for F64x8 {
    type Output = Self;
    /// The sign bit flipped, as `-x` on an `f64` (not `0 − x`, which differs on ±0).
    #[inline(always)]
    fn neg(self) -> Self {
        Self(unsafe { _mm512_xor_pd(self.0, _mm512_set1_pd(-0.0)) })
    }
}

impl Real for F64x8 {
    type Mask = __mmask8;
    type Narrow = super::avx2::F32x8;
    const WIDTH: usize = LANES;

    /// Rounded to f32 (`vcvtpd2ps`, to nearest, as `as f32`) into one 256-bit register.
    #[inline(always)]
    fn narrow(self) -> super::avx2::F32x8 {
        super::avx2::F32x8(unsafe { _mm512_cvtpd_ps(self.0) })
    }
    #[inline(always)]
    fn widen(x: super::avx2::F32x8) -> Self {
        Self(unsafe { _mm512_cvtps_pd(x.0) })
    }

    #[inline(always)]
    fn launch<K: Kernel>(k: K) -> K::Out {
        // SAFETY: see the module comment: this type is used only where the CPU has the
        // features `launch_avx512` enables.
        unsafe { super::launch_avx512(k) }
    }

    #[inline(always)]
    fn gather(col: &[f64], idx: &[u32]) -> Self {
        let idx: &[u32; LANES] = idx.try_into().expect("one index per lane");
        // Indices are read as signed 32-bit by the gather: a bound ≤ i32::MAX also keeps
        // every lane non-negative.
        let bound = col.len().min(i32::MAX as usize) as i32;
        // SAFETY: the unaligned load reads the 8 u32 of `idx`; the compare proves every
        // index < bound ≤ col.len() (unsigned), so the gather reads only inside `col`.
        unsafe {
            let vi = _mm256_loadu_si256(idx.as_ptr() as *const __m256i);
            let outside = _mm256_cmpge_epu32_mask(vi, _mm256_set1_epi32(bound));
            assert!(outside == 0, "gather index out of bounds");
            Self(_mm512_i32gather_pd::<8>(vi, col.as_ptr()))
        }
    }
    /// Eight 256-bit record loads and a transpose (4 inserts, 4 unpacks, 4 two-source
    /// permutes) instead of four gathers.
    #[inline(always)]
    fn gather4(rec: &[[f64; 4]], idx: &[u32]) -> [Self; 4] {
        let idx: &[u32; LANES] = idx.try_into().expect("one index per lane");
        // Written out, not as closures (a closure is compiled without this path's target
        // features; see `engine::simd`).
        let (r0, r1, r2, r3) = (
            &rec[idx[0] as usize],
            &rec[idx[1] as usize],
            &rec[idx[2] as usize],
            &rec[idx[3] as usize],
        );
        let (r4, r5, r6, r7) = (
            &rec[idx[4] as usize],
            &rec[idx[5] as usize],
            &rec[idx[6] as usize],
            &rec[idx[7] as usize],
        );
        // SAFETY: each load reads the 4 f64 of one bounds-checked record.
        unsafe {
            // z_a = [x y z r of record a | of record a + 4].
            let z0 = _mm512_insertf64x4::<1>(
                _mm512_castpd256_pd512(_mm256_loadu_pd(r0.as_ptr())),
                _mm256_loadu_pd(r4.as_ptr()),
            );
            let z1 = _mm512_insertf64x4::<1>(
                _mm512_castpd256_pd512(_mm256_loadu_pd(r1.as_ptr())),
                _mm256_loadu_pd(r5.as_ptr()),
            );
            let z2 = _mm512_insertf64x4::<1>(
                _mm512_castpd256_pd512(_mm256_loadu_pd(r2.as_ptr())),
                _mm256_loadu_pd(r6.as_ptr()),
            );
            let z3 = _mm512_insertf64x4::<1>(
                _mm512_castpd256_pd512(_mm256_loadu_pd(r3.as_ptr())),
                _mm256_loadu_pd(r7.as_ptr()),
            );
            // [x0 x1 z0 z1 | x4 x5 z4 z5], [y0 y1 r0 r1 | y4 y5 r4 r5], and for 2, 3, 6, 7.
            let (t0, t1) = (_mm512_unpacklo_pd(z0, z1), _mm512_unpackhi_pd(z0, z1));
            let (t2, t3) = (_mm512_unpacklo_pd(z2, z3), _mm512_unpackhi_pd(z2, z3));
            let lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
            let hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
            [
                Self(_mm512_permutex2var_pd(t0, lo, t2)),
                Self(_mm512_permutex2var_pd(t1, lo, t3)),
                Self(_mm512_permutex2var_pd(t0, hi, t2)),
                Self(_mm512_permutex2var_pd(t1, hi, t3)),
            ]
        }
    }
    #[inline(always)]
    fn load(col: &[f64], at: usize) -> Self {
        let s = &col[at..at + LANES];
        Self(unsafe { _mm512_loadu_pd(s.as_ptr()) })
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self::from_array(std::array::from_fn(f))
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.to_array()[l]
    }
    #[inline(always)]
    fn bitmask(m: __mmask8) -> u32 {
        m as u32
    }
    #[inline(always)]
    fn store_into(self, dst: &mut SimdReal, l: usize) {
        debug_assert_eq!(l, 0, "a whole block starts at lane 0");
        let a: &mut [f64; LANES] = dst.as_mut_array();
        unsafe { _mm512_storeu_pd(a.as_mut_ptr(), self.0) };
    }

    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self(unsafe { _mm512_set1_pd(x) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(unsafe { _mm512_sqrt_pd(self.0) })
    }
    /// Half away from zero, as `f64::round`: t = trunc(x) and x − t (exact), then t moved
    /// one away from zero where |x − t| ≥ ½. Integers beyond 2⁵² have x − t = 0; ±∞ gives
    /// NaN there, so it stays t = ±∞; NaN stays NaN.
    #[inline(always)]
    fn round(self) -> Self {
        unsafe {
            let t = _mm512_roundscale_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(self.0);
            let frac = _mm512_abs_pd(_mm512_sub_pd(self.0, t));
            let up = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(frac, _mm512_set1_pd(0.5));
            let sign = _mm512_and_pd(self.0, _mm512_set1_pd(-0.0));
            let one = _mm512_or_pd(_mm512_set1_pd(1.0), sign);
            Self(_mm512_mask_add_pd(t, up, t, one))
        }
    }
    #[inline(always)]
    fn gt(self, rhs: Self) -> __mmask8 {
        unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, rhs.0) }
    }
    #[inline(always)]
    fn lt(self, rhs: Self) -> __mmask8 {
        unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, rhs.0) }
    }
    #[inline(always)]
    fn and(a: __mmask8, b: __mmask8) -> __mmask8 {
        a & b
    }
    #[inline(always)]
    fn not(a: __mmask8) -> __mmask8 {
        !a
    }
    #[inline(always)]
    fn select(m: __mmask8, a: Self, b: Self) -> Self {
        // The blend takes its second operand where the mask bit is set.
        Self(unsafe { _mm512_mask_blend_pd(m, b.0, a.0) })
    }
}
