//! Floating-point kernels that reproduce, bit for bit, the arithmetic the golden trajectories
//! were computed with (NumPy on an AVX-512 machine).
//!
//! The reference implementation (RLPy's Pinball, run with NumPy) does its vector arithmetic in
//! NumPy. Two of NumPy's kernels round differently from the textbook formula, and the goldens
//! record those roundings:
//!
//! * **2-vector dot products and norms** (`a.dot(b)`, `np.linalg.norm(v)`) go to OpenBLAS, whose
//!   AVX-512 `ddot` kernel computes `a₀b₀` rounded and then adds `a₁b₁` with one fused
//!   multiply-add: `fma(a₁, b₁, a₀·b₀)`. [`dot2`] does the same.
//! * **`np.arctan2`** uses Intel SVML's AVX-512 `atan2` ("high accuracy" variant). It differs
//!   from the C library's `atan2` in the last bit for about 5 % of arguments. [`atan2`] follows
//!   the same algorithm step by step, so it returns the same bits on any machine:
//!   reduce `|y/x|` to `[0, 7/16]` with one of five base angles (0, atan ½, π/4, atan 3/2, π/2),
//!   divide with a reciprocal seed refined by two Newton steps, evaluate a degree-12 polynomial
//!   in `r²`, and add the base angle in double-double before restoring the quadrant.
//!   The reciprocal seed is the AVX-512 `VRCP14SD` instruction, emulated from a table of its
//!   results (`data/rcp14.bin`, see `data/rcp14_gen.c`).
//!
//! `sin`, `cos` and `sqrt` agree with the platform's libm on glibc (checked against NumPy), so
//! the physics calls `f64::sin`, `f64::cos` and `f64::sqrt` directly.
//!
//! Every `mul_add` here is a true fused multiply-add on every platform (Rust guarantees a single
//! rounding), so results do not depend on the CPU; only speed does.

use std::f64::consts::{FRAC_PI_2, PI};

/// `VRCP14SD` results: for each 16-bit mantissa prefix, the 16 result mantissa bits (LE u16).
static RCP14: &[u8; 131_072] = include_bytes!("../../data/rcp14.bin");

const SIGN: u64 = 1 << 63;

/// `a₀b₀ + a₁b₁` rounded as OpenBLAS's AVX-512 `ddot` rounds it: `fma(a₁, b₁, a₀·b₀)`.
#[inline]
pub fn dot2(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    a1.mul_add(b1, a0 * b0)
}

/// `√(x² + y²)` as `np.linalg.norm([x, y])` computes it: `sqrt(dot2(v, v))`.
#[inline]
pub fn norm2(x: f64, y: f64) -> f64 {
    dot2(x, y, x, y).sqrt()
}

/// Emulates `VRCP14SD` for a positive normal `b` whose reciprocal is normal.
#[inline]
fn rcp14(b: f64) -> f64 {
    let bits = b.to_bits();
    let i = ((bits >> 36) & 0xFFFF) as usize;
    let exponent = ((bits >> 52) & 0x7FF) as i64 - 1023;
    let mantissa = u16::from_le_bytes([RCP14[2 * i], RCP14[2 * i + 1]]) as u64;
    let out_exponent = if i == 0 { -exponent } else { -exponent - 1 };
    f64::from_bits((((out_exponent + 1023) as u64) << 52) | (mantissa << 36))
}

/// True when `a` (non-negative) is inside the range SVML handles on its main path,
/// `2⁻¹⁰²⁰ ≤ a < 2¹⁰⁰⁹`; zeros, subnormals, huge values, infinities and NaN are outside.
#[inline]
fn on_main_path(a: f64) -> bool {
    let hi = (a.to_bits() >> 32) as u32;
    (hi.wrapping_sub(0x8030_0000) as i32) < (0xFDD0_0000_u32 as i32)
}

#[inline]
fn f(bits: u64) -> f64 {
    f64::from_bits(bits)
}

/// `atan2(y, x)` with the exact results of NumPy's AVX-512 `np.arctan2` (module docs).
///
/// Outside SVML's main path: NaN in → NaN out; a zero argument gives the IEEE 754 results
/// (±0, ±π/2, ±π), exactly as SVML does; the remaining cases (a subnormal, huge or infinite
/// argument, never produced by Pinball) fall back to the platform's `atan2`, which may differ
/// from SVML in the last bit.
pub fn atan2(y: f64, x: f64) -> f64 {
    let ax = x.abs();
    let ay = y.abs();
    let sx = x.to_bits() & SIGN;
    let sy = y.to_bits() & SIGN;
    if !(on_main_path(ax) && on_main_path(ay)) {
        return atan2_special(y, x, ax, ay, sx, sy);
    }
    let x_negative = x < 0.0;
    // Which of the five reduction intervals |y/x| falls in.
    let above_7_16 = ax * 0.4375 < ay;
    let above_11_16 = ax * 0.6875 < ay;
    let above_19_16 = ax * 1.1875 < ay;
    let above_39_16 = ax * 2.4375 < ay;
    // Reduction a/b = (c·y − d·x)/(c·x + d·y) and base angle hi + lo = atan(d/c).
    let (d, base_hi, base_lo): (f64, f64, f64) = if above_39_16 {
        (1.0, f(0x3FF9_21FB_5444_2D18), f(0x3C91_A626_3314_5C07))
    } else if above_19_16 {
        (1.5, f(0x3FEF_730B_D281_F69B), f(0x3C70_0788_7AF0_CBBD))
    } else if above_11_16 {
        (1.0, f(0x3FE9_21FB_5444_2D18), f(0x3C81_A626_3314_5C07))
    } else {
        (0.5, f(0x3FDD_AC67_0561_BB4F), f(0x3C7A_2B7F_222F_65E2))
    };
    let (cx, cy) = if above_39_16 { (0.0, 0.0) } else { (ax, ay) };
    let b = if above_7_16 { d.mul_add(ay, cx) } else { ax };
    let a = if above_7_16 { (-d).mul_add(ax, cy) } else { ay };
    // 1/b from the 14-bit seed and two Newton steps.
    let mut inv = rcp14(b);
    let e = (-b).mul_add(inv, 1.0);
    inv = e.mul_add(inv, inv);
    let e = (-b).mul_add(inv, 1.0);
    inv = e.mul_add(inv, inv);
    // r = a/b as r_hi + r_lo.
    let r_hi = a * inv;
    let r2 = r_hi * r_hi;
    let residual = (-r_hi).mul_add(b, a);
    let r4 = r2 * r2;
    let mut lo = inv * residual;
    if above_7_16 {
        lo += base_lo;
    }
    // atan(r) ≈ r + r³·P(r²), P split into even and odd halves in r⁴.
    let mut p_odd = f(0x3F8B_E4FB_E673_3718).mul_add(r4, f(0x3FA6_AD55_58FE_19C9));
    let mut p_even = f(0xBFA0_4CD7_1F92_185E).mul_add(r4, f(0xBFAA_9E75_5CA1_3D23));
    p_odd = r4.mul_add(p_odd, f(0x3FAE_12F1_EDF7_C393));
    p_even = r4.mul_add(p_even, f(0xBFB1_108D_326C_68ED));
    p_odd = r4.mul_add(p_odd, f(0x3FB3_B132_B731_E73A));
    p_even = r4.mul_add(p_even, f(0xBFB7_45D1_1967_7A4F));
    p_odd = r4.mul_add(p_odd, f(0x3FBC_71C7_19F9_9F96));
    p_even = r4.mul_add(p_even, f(0xBFC2_4924_9244_1A21));
    p_odd = r4.mul_add(p_odd, f(0x3FC9_9999_9999_8F43));
    p_even = r4.mul_add(p_even, f(0xBFD5_5555_5555_5552));
    let p_r2 = r2.mul_add(p_odd, p_even) * r2;
    if x_negative {
        // The low part of π, with the sign of x.
        lo += f(0x3CA1_A640_0000_0000 ^ sx);
    }
    let mut angle = r_hi + r_hi.mul_add(p_r2, lo);
    if above_7_16 {
        angle += base_hi;
    }
    let mut angle = f(angle.to_bits() ^ sx);
    if x_negative {
        angle += PI;
    }
    f(angle.to_bits() | sy)
}

#[cold]
fn atan2_special(y: f64, x: f64, ax: f64, ay: f64, sx: u64, sy: u64) -> f64 {
    if x.is_nan() || y.is_nan() {
        return y + x;
    }
    if ax == 0.0 || ay == 0.0 {
        let base = if ay < ax || ay == 0.0 { 0.0 } else { FRAC_PI_2 };
        let mut angle = f(base.to_bits() | sx);
        if sx != 0 {
            angle += PI;
        }
        return f(angle.to_bits() | sy);
    }
    y.atan2(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (y, x, np.arctan2(y, x)) bit patterns, from NumPy 2.4 on an AVX-512 machine; each of
    /// these differs from glibc's `atan2` in the last bit.
    const NUMPY: &[(u64, u64, u64)] = &[
        (0x3FE8C2979A26B7F4, 0xBFFD51D5233C8BCA, 0x4005EFBC431C83B0),
        (0x3FF395505E097B4A, 0x3FFA8299A19A32A0, 0x3FE45C09123F2CEC),
        (0x3F49374434B92BCF, 0xBF5F0847D056B800, 0x40060BA26C922088),
        (0x3FF8592A2CA44ECE, 0x3FFF72934D3C76E0, 0x3FE5153B8372A7B0),
        (0x3FE1DB7CDC035128, 0xBFF8EB71346B317C, 0x4006615EE4454026),
        (0x3FF81FEA7D2D68E8, 0x3FDE7872BB5C32F8, 0x3FF43D357204D3BA),
        (0xBF5C7A7015930D77, 0xBFC3AEEB807AA5E0, 0xC0090AD5626166E0),
        (0x3FF2801D58FA7244, 0x3FD1DE7613E40BB0, 0x3FF5578288FA8632),
        (0xBFD33733DC875238, 0xBFF7374D3727D888, 0xC007801A4A22445E),
        (0x3FF77B726B8FD118, 0x3FCB61C3EB8C7C20, 0x3FF6D1210DC6123C),
        (0xBF5B612DDA943975, 0xBFCAC047F7E2C8B0, 0xC009119B2F3561A8),
        (0x3FF297EFD0332BFA, 0xBFD991DEAE04C9A0, 0x3FFE6E55DA481B20),
    ];

    #[test]
    fn zero_arguments_follow_ieee() {
        assert_eq!(atan2(0.0, 1.0).to_bits(), 0.0_f64.to_bits());
        assert_eq!(atan2(-0.0, 1.0).to_bits(), (-0.0_f64).to_bits());
        assert_eq!(atan2(0.0, -1.0), PI);
        assert_eq!(atan2(-0.0, -1.0), -PI);
        assert_eq!(atan2(-1.0, 0.0), -FRAC_PI_2);
        assert_eq!(atan2(1.0, -0.0), FRAC_PI_2);
        assert_eq!(atan2(0.0, -0.0), PI);
        assert_eq!(atan2(-0.0, 0.0).to_bits(), (-0.0_f64).to_bits());
        assert!(atan2(f64::NAN, 1.0).is_nan());
    }

    #[test]
    fn close_to_libm_everywhere() {
        let mut worst = 0_i64;
        for i in 0..20_000 {
            let t = i as f64 * 0.000_314_159;
            for (y, x) in [
                (t.sin() * 1.7, t.cos() * 0.9),
                (t * 1e-3, -1.0 + t),
                (-t, 1e-5 * t),
            ] {
                let ours = atan2(y, x);
                let libm = y.atan2(x);
                worst = worst.max((ours.to_bits() as i64 - libm.to_bits() as i64).abs());
            }
        }
        assert!(worst <= 1, "worst difference {worst} ulp");
    }

    #[test]
    fn rcp14_is_a_14_bit_reciprocal() {
        for i in 1..10_000 {
            let b = 0.37 + i as f64 * 0.001_7;
            let r = rcp14(b);
            assert!((r * b - 1.0).abs() < 1.0 / 16384.0, "b = {b}, r = {r}");
        }
        assert_eq!(rcp14(1.0), 1.0);
        assert_eq!(rcp14(4.0), 0.25);
    }

    #[test]
    fn dot_rounds_like_openblas() {
        // a0*b0 rounds, then one fused multiply-add: differs from the two-product sum here.
        let (a0, a1) = (0.1_f64, 0.7_f64);
        assert_eq!(dot2(a0, a1, a0, a1), a1.mul_add(a1, a0 * a0));
        assert_eq!(norm2(3.0, 4.0), 5.0);
    }

    #[test]
    fn matches_recorded_numpy_values() {
        for &(y, x, want) in NUMPY {
            let (y, x) = (f64::from_bits(y), f64::from_bits(x));
            let got = atan2(y, x);
            assert_eq!(
                got.to_bits(),
                want,
                "atan2({y:e}, {x:e}) = {got:e}, numpy {:e}",
                f64::from_bits(want)
            );
        }
    }
}
