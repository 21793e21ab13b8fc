//! The sRGB transfer function: image files store gamma-encoded values, while the renderer's
//! colours are linear ([`crate::math::Color`]), so every texel is decoded once at load.

use std::sync::LazyLock;

/// The exact sRGB EOTF (IEC 61966-2-1): encoded `c` in [0, 1] to linear light. The linear
/// segment near black and the 2.4 power above it meet at 0.04045.
pub fn to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// [`to_linear`] of each 8-bit code, `k / 255`: an 8-bit image is decoded by table look-up.
static TABLE_8: LazyLock<[f32; 256]> =
    LazyLock::new(|| std::array::from_fn(|k| to_linear(k as f64 / 255.0) as f32));

/// The linear value of the 8-bit sRGB code `k`.
#[inline]
pub fn linear_from_8(k: u8) -> f32 {
    TABLE_8[k as usize]
}

/// The linear value of the 16-bit sRGB code `k` (computed, not tabled: 65536 entries would
/// cost more to build than a texture's worth of powers).
#[inline]
pub fn linear_from_16(k: u16) -> f32 {
    to_linear(k as f64 / 65535.0) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_codes_0_128_and_255_decode_to_the_exact_eotf() {
        assert_eq!(linear_from_8(0), 0.0);
        assert_eq!(linear_from_8(255), 1.0);
        // ((128/255 + 0.055) / 1.055)^2.4 = 0.215860500...
        let mid = linear_from_8(128);
        assert!((mid - 0.215_860_5).abs() < 1e-7, "{mid}");
        // The linear segment: 10/255 = 0.0392 is below 0.04045.
        assert!((linear_from_8(10) as f64 - 10.0 / 255.0 / 12.92).abs() < 1e-9);
        // The two pieces meet: the function is continuous at the threshold.
        let (below, above) = (to_linear(0.04045), to_linear(0.04045 + 1e-12));
        assert!((above - below).abs() < 1e-7, "{below} {above}");
        assert_eq!(linear_from_16(0), 0.0);
        assert_eq!(linear_from_16(65535), 1.0);
        assert!((linear_from_16(128 * 257) - mid).abs() < 1e-6);
    }
}
