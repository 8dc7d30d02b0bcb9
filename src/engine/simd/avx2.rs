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
    type Narrow = F32x8;
    const WIDTH: usize = LANES;

    /// Each half rounded to f32 (`vcvtpd2ps`, to nearest as MXCSR has it by default,
    /// the rounding of `as f32`), the two joined.
    #[inline(always)]
    fn narrow(self) -> F32x8 {
        unsafe {
            F32x8(_mm256_set_m128(
                _mm256_cvtpd_ps(self.0[1]),
                _mm256_cvtpd_ps(self.0[0]),
            ))
        }
    }
    #[inline(always)]
    fn widen(x: F32x8) -> Self {
        unsafe {
            Self([
                _mm256_cvtps_pd(_mm256_castps256_ps128(x.0)),
                _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(x.0)),
            ])
        }
    }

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
    /// Eight 256-bit record loads and two 4 × 4 transposes (4 unpacks and 4 128-bit
    /// permutes each) instead of 32 scalar loads.
    #[inline(always)]
    fn gather4(rec: &[[f64; 4]], idx: &[u32]) -> [Self; 4] {
        let idx: &[u32; LANES] = idx.try_into().expect("one index per lane");
        // Written out, not as closures (see `engine::simd`). SAFETY: each load reads the
        // 4 f64 of one bounds-checked record.
        unsafe {
            let (a0, a1, a2, a3) = (
                _mm256_loadu_pd(rec[idx[0] as usize].as_ptr()),
                _mm256_loadu_pd(rec[idx[1] as usize].as_ptr()),
                _mm256_loadu_pd(rec[idx[2] as usize].as_ptr()),
                _mm256_loadu_pd(rec[idx[3] as usize].as_ptr()),
            );
            let (b0, b1, b2, b3) = (
                _mm256_loadu_pd(rec[idx[4] as usize].as_ptr()),
                _mm256_loadu_pd(rec[idx[5] as usize].as_ptr()),
                _mm256_loadu_pd(rec[idx[6] as usize].as_ptr()),
                _mm256_loadu_pd(rec[idx[7] as usize].as_ptr()),
            );
            // [x0 x1 z0 z1], [y0 y1 r0 r1], [x2 x3 z2 z3], [y2 y3 r2 r3] per half.
            let (s0, s1) = (_mm256_unpacklo_pd(a0, a1), _mm256_unpackhi_pd(a0, a1));
            let (s2, s3) = (_mm256_unpacklo_pd(a2, a3), _mm256_unpackhi_pd(a2, a3));
            let (u0, u1) = (_mm256_unpacklo_pd(b0, b1), _mm256_unpackhi_pd(b0, b1));
            let (u2, u3) = (_mm256_unpacklo_pd(b2, b3), _mm256_unpackhi_pd(b2, b3));
            [
                Self([
                    _mm256_permute2f128_pd::<0x20>(s0, s2),
                    _mm256_permute2f128_pd::<0x20>(u0, u2),
                ]),
                Self([
                    _mm256_permute2f128_pd::<0x20>(s1, s3),
                    _mm256_permute2f128_pd::<0x20>(u1, u3),
                ]),
                Self([
                    _mm256_permute2f128_pd::<0x31>(s0, s2),
                    _mm256_permute2f128_pd::<0x31>(u0, u2),
                ]),
                Self([
                    _mm256_permute2f128_pd::<0x31>(s1, s3),
                    _mm256_permute2f128_pd::<0x31>(u1, u3),
                ]),
            ]
        }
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

/// 8 × f32 in one AVX register: the narrow lanes of the `mixed` precision on the AVX2 and
/// AVX-512 paths (both have AVX2; the law's f32 arithmetic fits one 256-bit register).
/// Masks are all-ones lanes of the same type.
#[derive(Clone, Copy)]
pub struct F32x8(pub(crate) __m256);

impl F32x8 {
    #[inline(always)]
    fn to_array(self) -> [f32; LANES] {
        let mut a = [0.0f32; LANES];
        unsafe { _mm256_storeu_ps(a.as_mut_ptr(), self.0) };
        a
    }

    #[inline(always)]
    fn from_f64(p: &[f64; LANES]) -> Self {
        F64x8::load_from(p).narrow()
    }
}

impl std::fmt::Debug for F32x8 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.to_array().fmt(f)
    }
}

impl Default for F32x8 {
    #[inline(always)]
    fn default() -> Self {
        Self(unsafe { _mm256_setzero_ps() })
    }
}

impl PartialEq for F32x8 {
    fn eq(&self, other: &Self) -> bool {
        self.to_array() == other.to_array()
    }
}

macro_rules! binary32 {
    ($Op:ident, $op:ident, $intr:ident) => {
        impl $Op for F32x8 {
            type Output = Self;
            #[inline(always)]
            fn $op(self, rhs: Self) -> Self {
                Self(unsafe { $intr(self.0, rhs.0) })
            }
        }
    };
}
binary32!(Add, add, _mm256_add_ps);
binary32!(Sub, sub, _mm256_sub_ps);
binary32!(Mul, mul, _mm256_mul_ps);
binary32!(Div, div, _mm256_div_ps);

impl Neg for F32x8 {
    type Output = Self;
    /// The sign bit flipped, as `-x` on an `f32`.
    #[inline(always)]
    fn neg(self) -> Self {
        Self(unsafe { _mm256_xor_ps(self.0, _mm256_set1_ps(-0.0)) })
    }
}

impl Real for F32x8 {
    type Mask = F32x8;
    type Narrow = F32x8;
    const WIDTH: usize = LANES;

    #[inline(always)]
    fn narrow(self) -> F32x8 {
        self
    }
    #[inline(always)]
    fn widen(x: F32x8) -> Self {
        x
    }
    #[inline(always)]
    fn gather(col: &[f64], idx: &[u32]) -> Self {
        let idx: &[u32; LANES] = idx.try_into().expect("one index per lane");
        Self::from_f64(&std::array::from_fn(|l| col[idx[l] as usize]))
    }
    #[inline(always)]
    fn load(col: &[f64], at: usize) -> Self {
        Self::from_f64(col[at..at + LANES].try_into().expect("lanes"))
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self::from_f64(&std::array::from_fn(f))
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        f64::from(self.to_array()[l])
    }
    #[inline(always)]
    fn bitmask(m: F32x8) -> u32 {
        unsafe { _mm256_movemask_ps(m.0) as u32 }
    }
    #[inline(always)]
    fn store_into(self, dst: &mut SimdReal, l: usize) {
        F64x8::widen(self).store_into(dst, l)
    }
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self(unsafe { _mm256_set1_ps(x as f32) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(unsafe { _mm256_sqrt_ps(self.0) })
    }
    /// Half away from zero, as `f32::round` (the method of [`F64x8::round`]).
    #[inline(always)]
    fn round(self) -> Self {
        let x = self.0;
        Self(unsafe {
            let t = _mm256_round_ps::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(x);
            let sign = _mm256_set1_ps(-0.0);
            let frac = _mm256_andnot_ps(sign, _mm256_sub_ps(x, t));
            let up = _mm256_cmp_ps::<_CMP_GE_OQ>(frac, _mm256_set1_ps(0.5));
            let one = _mm256_or_ps(_mm256_set1_ps(1.0), _mm256_and_ps(x, sign));
            _mm256_blendv_ps(t, _mm256_add_ps(t, one), up)
        })
    }
    #[inline(always)]
    fn gt(self, rhs: Self) -> F32x8 {
        Self(unsafe { _mm256_cmp_ps::<_CMP_GT_OQ>(self.0, rhs.0) })
    }
    #[inline(always)]
    fn lt(self, rhs: Self) -> F32x8 {
        Self(unsafe { _mm256_cmp_ps::<_CMP_LT_OQ>(self.0, rhs.0) })
    }
    #[inline(always)]
    fn and(a: F32x8, b: F32x8) -> F32x8 {
        Self(unsafe { _mm256_and_ps(a.0, b.0) })
    }
    #[inline(always)]
    fn not(a: F32x8) -> F32x8 {
        Self(unsafe { _mm256_xor_ps(a.0, _mm256_castsi256_ps(_mm256_set1_epi32(-1))) })
    }
    #[inline(always)]
    fn select(m: F32x8, a: Self, b: Self) -> Self {
        Self(unsafe { _mm256_blendv_ps(b.0, a.0, m.0) })
    }
}
