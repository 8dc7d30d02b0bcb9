//! The arithmetic the contact law is written in: one trait, [`Real`], for a single `f64`
//! and for a lane of [`LANES`] of them ([`SimdReal`]), so the scalar reference and the
//! SIMD kernel evaluate one formula (`contact::hertz_mindlin::law`).
//!
//! Only IEEE-exact operations are offered (+ − × ÷ √, compares, selects; no fused
//! multiply–add, no approximate reciprocal), and `min`/`max` are defined as a compare and a
//! select on both types, so a lane computes bit for bit what the scalar path computes for
//! the same pair. (`f64::max` and `wide`'s `max` differ on ±0 ties and NaN; a select on
//! `>` is the same on both.) The build uses `target-cpu=native` but Rust never contracts
//! `a * b + c` into an FMA on its own, so the order written is the order evaluated.

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

use wide::f64x8;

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
    fn round_agrees_lane_for_lane() {
        let a = [0.5, -0.5, 1.5, 2.5, 0.49999999999999994, -2.5, 1e300, -0.0];
        let r = Real::round(f64x8::from(a)).to_array();
        for l in 0..LANES {
            assert_eq!(r[l].to_bits(), a[l].round().to_bits(), "lane {l}");
        }
    }
}
