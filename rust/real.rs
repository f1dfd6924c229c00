//! The number type of the spline and constraint code: `f64` for evaluation, `Dual` (a
//! forward-mode derivative) for the exact Jacobian of the constraint vector. Generic code is
//! monomorphised, so the `f64` path compiles to what it would be without the trait.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

pub trait Real:
    Copy
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + From<f64>
{
    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
    fn value(self) -> f64;

    /// `self * c` for a constant `c`: the same bits as `self * Self::from(c)`, which a
    /// derivative type may compute without the constant's zero derivatives.
    #[inline(always)]
    fn scale(self, c: f64) -> Self {
        self * Self::from(c)
    }
    /// `self / c` for a constant `c`: the same bits as `self / Self::from(c)`.
    #[inline(always)]
    fn div_const(self, c: f64) -> Self {
        self / Self::from(c)
    }
    /// `self + c` for a constant `c`: the same bits as `self + Self::from(c)`.
    #[inline(always)]
    fn shift(self, c: f64) -> Self {
        self + Self::from(c)
    }
}

impl Real for f64 {
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn value(self) -> f64 {
        self
    }
}

/// `min` and `max` by comparison (a NaN operand propagates when it is the first).
#[inline(always)]
pub fn min<T: Real>(a: T, b: T) -> T {
    if b < a {
        b
    } else {
        a
    }
}
#[inline(always)]
pub fn max<T: Real>(a: T, b: T) -> T {
    if b > a {
        b
    } else {
        a
    }
}

/// A value and its derivative along one direction: arithmetic on it carries the derivative
/// exactly (the chain rule, operation by operation). Ordered and compared by value.
#[derive(Debug, Clone, Copy)]
pub struct Dual {
    pub value: f64,
    pub derivative: f64,
}

impl Dual {
    pub fn variable(value: f64) -> Dual {
        Dual { value, derivative: 1.0 }
    }
}

impl From<f64> for Dual {
    fn from(value: f64) -> Dual {
        Dual { value, derivative: 0.0 }
    }
}

impl PartialEq for Dual {
    fn eq(&self, other: &Dual) -> bool {
        self.value == other.value
    }
}

impl PartialOrd for Dual {
    fn partial_cmp(&self, other: &Dual) -> Option<std::cmp::Ordering> {
        self.value.partial_cmp(&other.value)
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual { value: self.value + o.value, derivative: self.derivative + o.derivative }
    }
}
impl AddAssign for Dual {
    fn add_assign(&mut self, o: Dual) {
        *self = *self + o;
    }
}
impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual { value: self.value - o.value, derivative: self.derivative - o.derivative }
    }
}
impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual { value: self.value * o.value, derivative: self.derivative * o.value + self.value * o.derivative }
    }
}
impl Div for Dual {
    type Output = Dual;
    fn div(self, o: Dual) -> Dual {
        let value = self.value / o.value;
        Dual { value, derivative: (self.derivative - value * o.derivative) / o.value }
    }
}
impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual { value: -self.value, derivative: -self.derivative }
    }
}

impl Real for Dual {
    fn abs(self) -> Dual {
        if self.value < 0.0 {
            -self
        } else {
            self
        }
    }
    fn sqrt(self) -> Dual {
        let value = self.value.sqrt();
        Dual { value, derivative: self.derivative / (2.0 * value) }
    }
    fn value(self) -> f64 {
        self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dual_derivatives_match_calculus() {
        // f(x) = sqrt(x) * x / (x + 1) - |x - 3|, at x = 2: f' = 1/(2 sqrt2) * 2/3 + sqrt2 / 9 + 1.
        let x = Dual::variable(2.0);
        let f = x.sqrt() * x / (x + Dual::from(1.0)) - (x - Dual::from(3.0)).abs();
        let expected = 2.0 / (3.0 * 2.0 * 2f64.sqrt()) + 2f64.sqrt() / 9.0 + 1.0;
        assert!((f.derivative - expected).abs() < 1e-15);
        assert!((f.value - (2f64.sqrt() * 2.0 / 3.0 - 1.0)).abs() < 1e-15);
    }
}
