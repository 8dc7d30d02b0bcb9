//! Morton (Z-order) codes of integer cell coordinates, 21 bits per axis.

/// Spread the low 21 bits of `v` so that bit k lands at bit 3k.
#[inline]
fn spread(v: u32) -> u64 {
    let mut x = (v as u64) & 0x1f_ffff;
    x = (x | (x << 32)) & 0x1f00000000ffff;
    x = (x | (x << 16)) & 0x1f0000ff0000ff;
    x = (x | (x << 8)) & 0x100f00f00f00f00f;
    x = (x | (x << 4)) & 0x10c30c30c30c30c3;
    x = (x | (x << 2)) & 0x1249249249249249;
    x
}

/// Interleave the bits of three cell coordinates: x in bit 0, y in bit 1, z in bit 2.
#[inline]
pub fn encode(cx: u32, cy: u32, cz: u32) -> u64 {
    spread(cx) | (spread(cy) << 1) | (spread(cz) << 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(cx: u32, cy: u32, cz: u32) -> u64 {
        let mut code = 0u64;
        for b in 0..21 {
            code |= (((cx >> b) & 1) as u64) << (3 * b);
            code |= (((cy >> b) & 1) as u64) << (3 * b + 1);
            code |= (((cz >> b) & 1) as u64) << (3 * b + 2);
        }
        code
    }

    #[test]
    fn matches_bitwise_interleave() {
        let mut s = 12345u64;
        for _ in 0..1000 {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let (a, b, c) = (
                (s >> 11) as u32 & 0x1f_ffff,
                (s >> 23) as u32 & 0x1f_ffff,
                (s >> 41) as u32 & 0x1f_ffff,
            );
            assert_eq!(encode(a, b, c), naive(a, b, c));
        }
        assert_eq!(encode(1, 0, 0), 1);
        assert_eq!(encode(0, 1, 0), 2);
        assert_eq!(encode(0, 0, 1), 4);
    }
}
