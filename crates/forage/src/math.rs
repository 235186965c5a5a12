//! Every transcendental function the library evaluates, from one implementation compiled into
//! it: the `libm` crate (a port of FreeBSD's msun to Rust, built from IEEE 754 additions,
//! multiplications, divisions and square roots, each correctly rounded on every target), never
//! the platform's C library, whose `sin`, `atan2`, `exp` and `ln` round differently on glibc,
//! musl, macOS, Windows and WebAssembly. With no fused multiply-add (Rust never contracts
//! `a * b + c`) and no sum whose order depends on threads or vector width, a run then gives
//! the same bits on every machine.
//!
//! The methods of `f64` that call the platform (`sin`, `cos`, `sin_cos`, `atan2`, `exp`, `ln`,
//! `powf`, `powi`, `hypot`, …) are refused in the library by clippy's `disallowed_methods`
//! (`clippy.toml`); `sqrt`, `abs`, `floor` and the like are exact and stay.

/// sin x and cos x.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// cos x.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// The angle of (x, y) from the x axis, in [−π, π].
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// arctan x.
#[inline]
pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}

/// eˣ.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// The natural logarithm of x.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// The decimal logarithm of x.
#[inline]
pub fn log10(x: f64) -> f64 {
    libm::log10(x)
}

/// xʸ.
#[inline]
pub fn pow(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// xⁿ for a whole n, by repeated squaring in a fixed order (the platform's `powi` may expand
/// it in another order and round differently).
pub fn powi(x: f64, n: u32) -> f64 {
    let (mut result, mut base, mut n) = (1.0, x, n);
    while n > 0 {
        if n & 1 == 1 {
            result *= base;
        }
        base *= base;
        n >>= 1;
    }
    result
}

/// √(x² + y²) without undue overflow or underflow.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

/// sin x and cos x for a turn the step draws (a small noise angle, most often): a polynomial
/// on [−π/4, π/4], where it agrees with `sin_cos` to within an ulp or two, and `sin_cos`
/// beyond. A noise angle of a few degrees then costs a dozen multiplications instead of a
/// call with its argument reduction.
#[inline]
pub fn sin_cos_small(x: f64) -> (f64, f64) {
    if x.abs() > std::f64::consts::FRAC_PI_4 {
        return sin_cos(x);
    }
    // Taylor series to x¹⁵ and x¹⁶: on |x| ≤ π/4 the first term left out is below 5·10⁻¹⁷, under
    // half an ulp of the result.
    let z = x * x;
    let sin = x
        * (1.0
            + z * (-1.0 / 6.0
                + z * (1.0 / 120.0
                    + z * (-1.0 / 5040.0
                        + z * (1.0 / 362_880.0
                            + z * (-1.0 / 39_916_800.0
                                + z * (1.0 / 6_227_020_800.0 + z * (-1.0 / 1_307_674_368_000.0))))))));
    let cos = 1.0
        + z * (-0.5
            + z * (1.0 / 24.0
                + z * (-1.0 / 720.0
                    + z * (1.0 / 40_320.0
                        + z * (-1.0 / 3_628_800.0
                            + z * (1.0 / 479_001_600.0
                                + z * (-1.0 / 87_178_291_200.0 + z * (1.0 / 20_922_789_888_000.0))))))));
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The polynomial agrees with libm's sine and cosine over its range and hands over past it.
    #[test]
    fn small_angles_agree_with_the_full_functions() {
        let steps = 200_000;
        for k in 0..=steps {
            let x = -1.0 + 2.0 * k as f64 / steps as f64;
            let (s, c) = sin_cos_small(x);
            let (s0, c0) = sin_cos(x);
            assert!((s - s0).abs() <= 4e-16 && (c - c0).abs() <= 4e-16, "x {x}: {s} {c} vs {s0} {c0}");
            assert!((s * s + c * c - 1.0).abs() < 1e-15, "x {x}");
        }
    }

    #[test]
    fn powers_are_repeated_products() {
        let check = |x: f64, n: u32, want: f64| assert_eq!(powi(x, n), want, "{x}^{n}");
        check(2.0, 0, 1.0);
        check(2.0, 10, 1024.0);
        check(0.5, 3, 0.125);
        check(-3.0, 3, -27.0);
        assert!((powi(0.9, 20) - pow(0.9, 20.0)).abs() < 1e-15);
    }

    /// A few values known exactly, and identities that hold to rounding.
    #[test]
    fn the_functions_are_the_functions() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(atan2(0.0, 1.0), 0.0);
        assert_eq!(atan2(1.0, 0.0), std::f64::consts::FRAC_PI_2);
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(log10(1000.0), 3.0);
        assert_eq!(hypot(3.0, 4.0), 5.0);
        for x in [0.1, 0.7, 2.5, 9.0] {
            assert!((exp(ln(x)) - x).abs() < 1e-15 * x.max(1.0));
            let (s, c) = sin_cos(x);
            assert!((atan2(s, c) - x.rem_euclid(std::f64::consts::TAU)).abs() < 1e-14 || x > std::f64::consts::PI);
        }
    }
}
