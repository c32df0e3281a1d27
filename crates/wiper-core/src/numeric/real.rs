//! Scalars the model is generic over: `f64`, and a forward-mode dual number that carries
//! one directional derivative, used for the exact time derivatives dR/dt of event functions.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A real scalar with the few functions the model needs.
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// Lifts a constant (zero derivative).
    fn c(v: f64) -> Self;
    /// The value (the real part of a dual number).
    fn re(self) -> f64;
    fn sin_cos(self) -> (Self, Self);
    fn exp(self) -> Self;
    /// The odd power sign(x) |x|^n (n ≥ 1): x^n for x ≥ 0, continued smoothly below zero.
    fn spow(self, n: f64) -> Self;
    /// The square root (of x > 0).
    fn sqrt(self) -> Self;
    fn sqr(self) -> Self {
        self * self
    }
}

impl Real for f64 {
    #[inline(always)]
    fn c(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self
    }
    /// The `libm` crate's (musl's) sincos: pure Rust, so the same bits on every platform, and
    /// faster on the model's small angles than glibc's (the 5° round trip: 43.3 → 40.9 ms side by
    /// side). glibc's exp and pow stay: the crate's are slower (5.4 vs 4.4 ns, 31 vs 12 ns).
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        libm::sincos(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline(always)]
    fn spow(self, n: f64) -> Self {
        self.signum() * self.abs().powf(n)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}

/// `v + d·ε` with ε² = 0: evaluating a function on it gives the value and the derivative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual {
    pub v: f64,
    pub d: f64,
}

impl Dual {
    pub fn new(v: f64, d: f64) -> Self {
        Dual { v, d }
    }
}

impl Add for Dual {
    type Output = Dual;
    #[inline(always)]
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.v + o.v, self.d + o.d)
    }
}
impl Sub for Dual {
    type Output = Dual;
    #[inline(always)]
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.v - o.v, self.d - o.d)
    }
}
impl Mul for Dual {
    type Output = Dual;
    #[inline(always)]
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self.v * o.v, self.d * o.v + self.v * o.d)
    }
}
impl Div for Dual {
    type Output = Dual;
    #[inline(always)]
    fn div(self, o: Dual) -> Dual {
        let q = self.v / o.v;
        Dual::new(q, (self.d - q * o.d) / o.v)
    }
}
impl Neg for Dual {
    type Output = Dual;
    #[inline(always)]
    fn neg(self) -> Dual {
        Dual::new(-self.v, -self.d)
    }
}

impl Real for Dual {
    #[inline(always)]
    fn c(v: f64) -> Self {
        Dual::new(v, 0.0)
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = libm::sincos(self.v);
        (Dual::new(s, c * self.d), Dual::new(c, -s * self.d))
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let e = self.v.exp();
        Dual::new(e, e * self.d)
    }
    #[inline(always)]
    fn spow(self, n: f64) -> Self {
        let a = self.v.abs();
        Dual::new(self.v.signum() * a.powf(n), n * a.powf(n - 1.0) * self.d)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        Dual::new(s, 0.5 * self.d / s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dual_derivatives_match_calculus() {
        // g(x) = exp(sin x) * x / (1 + x^2), g' by hand.
        let x = 0.7;
        let g = |x: Dual| {
            let (s, _) = x.sin_cos();
            s.exp() * x / (Dual::c(1.0) + x * x)
        };
        let r = g(Dual::new(x, 1.0));
        let val = x.sin().exp() * x / (1.0 + x * x);
        let der = val * x.cos() + x.sin().exp() * (1.0 - x * x) / (1.0 + x * x).powi(2);
        assert!((r.v - val).abs() < 1e-15);
        assert!((r.d - der).abs() < 1e-14, "{} vs {}", r.d, der);
    }

    #[test]
    fn the_odd_power_and_its_derivative() {
        for (x, n) in [(0.3, 1.5), (-0.3, 1.5), (2.0, 1.0), (-1e-3, 2.5)] {
            let r = Dual::new(x, 1.0).spow(n);
            let exact = x.signum() * f64::abs(x).powf(n);
            let h = 1e-6 * f64::abs(x);
            let slope = ((x + h).spow(n) - (x - h).spow(n)) / (2.0 * h);
            assert!((r.v - exact).abs() < 1e-15 && (r.v - x.spow(n)).abs() == 0.0);
            assert!((r.d - slope).abs() < 1e-7 * slope.abs(), "{x}^{n}: {} vs {slope}", r.d);
        }
    }
}
