//! Second-order forward-mode differentiation over a few variables: `Hyper<D>` carries a value,
//! its gradient and its Hessian with respect to `D` local variables, exactly (the chain rule,
//! operation by operation). The simultaneous formulation (`simultaneous`) is a sum of small
//! elements, each a polynomial or rational function of at most eight variables, so its exact
//! sparse Jacobian and Hessian of the Lagrangian are assembled from one `Hyper` pass per
//! element, with no hand-derived second derivatives to get wrong.

use crate::real::Real;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

#[derive(Debug, Clone, Copy)]
pub struct Hyper<const D: usize> {
    pub value: f64,
    pub gradient: [f64; D],
    /// Symmetric: only the lower triangle (`hessian[i][j]`, `j <= i`) is kept (the upper is
    /// not computed, which halves the cost); read it with `second`.
    pub hessian: [[f64; D]; D],
}

impl<const D: usize> Hyper<D> {
    /// The second derivative with respect to local variables `i` and `j`, in either order.
    #[inline(always)]
    pub fn second(&self, i: usize, j: usize) -> f64 {
        if j <= i {
            self.hessian[i][j]
        } else {
            self.hessian[j][i]
        }
    }

    /// Local variable `index` at `value`: gradient the unit vector, Hessian zero.
    pub fn variable(value: f64, index: usize) -> Hyper<D> {
        let mut out = Hyper::from(value);
        out.gradient[index] = 1.0;
        out
    }

    /// `self.hessian += c * other.hessian` (the lower triangle; the value and gradient are left
    /// alone): a multiplier-weighted sum of Hessians, each entry `c * h` added in turn.
    #[inline(always)]
    pub fn add_hessian_times(&mut self, c: f64, other: &Hyper<D>) {
        for i in 0..D {
            for j in 0..=i {
                self.hessian[i][j] += c * other.hessian[i][j];
            }
        }
    }

    /// `g(self)` from `g`, `g'` and `g''` at `self.value`.
    #[inline(always)]
    fn chain(self, g: f64, dg: f64, ddg: f64) -> Hyper<D> {
        let mut out = Hyper::from(g);
        for i in 0..D {
            out.gradient[i] = dg * self.gradient[i];
            for j in 0..=i {
                out.hessian[i][j] = dg * self.hessian[i][j] + ddg * self.gradient[i] * self.gradient[j];
            }
        }
        out
    }
}

impl<const D: usize> From<f64> for Hyper<D> {
    fn from(value: f64) -> Hyper<D> {
        Hyper { value, gradient: [0.0; D], hessian: [[0.0; D]; D] }
    }
}

impl<const D: usize> PartialEq for Hyper<D> {
    fn eq(&self, other: &Hyper<D>) -> bool {
        self.value == other.value
    }
}

impl<const D: usize> PartialOrd for Hyper<D> {
    fn partial_cmp(&self, other: &Hyper<D>) -> Option<std::cmp::Ordering> {
        self.value.partial_cmp(&other.value)
    }
}

impl<const D: usize> Add for Hyper<D> {
    type Output = Hyper<D>;
    #[inline(always)]
    fn add(mut self, o: Hyper<D>) -> Hyper<D> {
        self += o;
        self
    }
}

impl<const D: usize> AddAssign for Hyper<D> {
    #[inline(always)]
    fn add_assign(&mut self, o: Hyper<D>) {
        self.value += o.value;
        for i in 0..D {
            self.gradient[i] += o.gradient[i];
            for j in 0..=i {
                self.hessian[i][j] += o.hessian[i][j];
            }
        }
    }
}

impl<const D: usize> Sub for Hyper<D> {
    type Output = Hyper<D>;
    #[inline(always)]
    fn sub(self, o: Hyper<D>) -> Hyper<D> {
        self + (-o)
    }
}

impl<const D: usize> Neg for Hyper<D> {
    type Output = Hyper<D>;
    #[inline(always)]
    fn neg(mut self) -> Hyper<D> {
        self.value = -self.value;
        for i in 0..D {
            self.gradient[i] = -self.gradient[i];
            for j in 0..=i {
                self.hessian[i][j] = -self.hessian[i][j];
            }
        }
        self
    }
}

impl<const D: usize> Mul for Hyper<D> {
    type Output = Hyper<D>;
    #[inline(always)]
    fn mul(self, o: Hyper<D>) -> Hyper<D> {
        let mut out = Hyper::from(self.value * o.value);
        for i in 0..D {
            out.gradient[i] = self.value * o.gradient[i] + o.value * self.gradient[i];
            for j in 0..=i {
                out.hessian[i][j] = self.value * o.hessian[i][j]
                    + o.value * self.hessian[i][j]
                    + self.gradient[i] * o.gradient[j]
                    + o.gradient[i] * self.gradient[j];
            }
        }
        out
    }
}

impl<const D: usize> Div for Hyper<D> {
    type Output = Hyper<D>;
    #[inline(always)]
    fn div(self, o: Hyper<D>) -> Hyper<D> {
        let r = 1.0 / o.value;
        self * o.chain(r, -r * r, 2.0 * r * r * r)
    }
}

impl<const D: usize> Real for Hyper<D> {
    // The constant's gradient and Hessian are zero: its product, quotient and sum touch
    // only `self`'s entries (D^2 / 2 products instead of 2 D^2), with the same bits as the
    // full operation (which adds exact zeros), so that the Hessian is the one tested.
    #[inline(always)]
    fn scale(mut self, c: f64) -> Hyper<D> {
        self.value *= c;
        for i in 0..D {
            self.gradient[i] *= c;
            for j in 0..=i {
                self.hessian[i][j] *= c;
            }
        }
        self
    }
    #[inline(always)]
    fn div_const(self, c: f64) -> Hyper<D> {
        // As `Div`: the product with the reciprocal.
        self.scale(1.0 / c)
    }
    #[inline(always)]
    fn shift(mut self, c: f64) -> Hyper<D> {
        self.value += c;
        self
    }
    fn abs(self) -> Hyper<D> {
        if self.value < 0.0 {
            -self
        } else {
            self
        }
    }
    fn sqrt(self) -> Hyper<D> {
        let s = self.value.sqrt();
        self.chain(s, 0.5 / s, -0.25 / (s * self.value))
    }
    fn value(self) -> f64 {
        self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hyper_derivatives_match_calculus() {
        // f(x, y) = x^2 y / (x + y) + sqrt(x): derivatives by hand.
        let (x0, y0) = (1.3, 0.7);
        let (x, y) = (Hyper::<2>::variable(x0, 0), Hyper::<2>::variable(y0, 1));
        let f = x * x * y / (x + y) + x.sqrt();
        let s = x0 + y0;
        let value = x0 * x0 * y0 / s + x0.sqrt();
        let fx = (2.0 * x0 * y0 * s - x0 * x0 * y0) / (s * s) + 0.5 / x0.sqrt();
        let fy = (x0 * x0 * s - x0 * x0 * y0) / (s * s);
        // x^2 y / s = x^2 y s^-1: second derivatives.
        let fxx = 2.0 * y0 / s - 4.0 * x0 * y0 / (s * s) + 2.0 * x0 * x0 * y0 / (s * s * s) - 0.25 / x0.powf(1.5);
        let fyy = -2.0 * x0 * x0 / (s * s) + 2.0 * x0 * x0 * y0 / (s * s * s);
        let fxy = 2.0 * x0 / s - 2.0 * x0 * y0 / (s * s) - x0 * x0 / (s * s) + 2.0 * x0 * x0 * y0 / (s * s * s);
        for (got, want) in [
            (f.value, value),
            (f.gradient[0], fx),
            (f.gradient[1], fy),
            (f.second(0, 0), fxx),
            (f.second(1, 1), fyy),
            (f.second(0, 1), fxy),
            (f.second(1, 0), fxy),
        ] {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }
}

/// First-order forward mode over `D` local variables: a value and its gradient. The
/// Jacobian needs no second derivatives, and this costs `D` operations per operation where
/// `Hyper` costs `D^2`.
#[derive(Debug, Clone, Copy)]
pub struct Gradient<const D: usize> {
    pub value: f64,
    pub gradient: [f64; D],
}

impl<const D: usize> Gradient<D> {
    pub fn variable(value: f64, index: usize) -> Gradient<D> {
        let mut out = Gradient::from(value);
        out.gradient[index] = 1.0;
        out
    }
}

impl<const D: usize> From<f64> for Gradient<D> {
    fn from(value: f64) -> Gradient<D> {
        Gradient { value, gradient: [0.0; D] }
    }
}

impl<const D: usize> PartialEq for Gradient<D> {
    fn eq(&self, other: &Gradient<D>) -> bool {
        self.value == other.value
    }
}

impl<const D: usize> PartialOrd for Gradient<D> {
    fn partial_cmp(&self, other: &Gradient<D>) -> Option<std::cmp::Ordering> {
        self.value.partial_cmp(&other.value)
    }
}

impl<const D: usize> Add for Gradient<D> {
    type Output = Gradient<D>;
    #[inline(always)]
    fn add(mut self, o: Gradient<D>) -> Gradient<D> {
        self += o;
        self
    }
}

impl<const D: usize> AddAssign for Gradient<D> {
    #[inline(always)]
    fn add_assign(&mut self, o: Gradient<D>) {
        self.value += o.value;
        for i in 0..D {
            self.gradient[i] += o.gradient[i];
        }
    }
}

impl<const D: usize> Sub for Gradient<D> {
    type Output = Gradient<D>;
    #[inline(always)]
    fn sub(self, o: Gradient<D>) -> Gradient<D> {
        self + (-o)
    }
}

impl<const D: usize> Neg for Gradient<D> {
    type Output = Gradient<D>;
    #[inline(always)]
    fn neg(mut self) -> Gradient<D> {
        self.value = -self.value;
        for g in &mut self.gradient {
            *g = -*g;
        }
        self
    }
}

impl<const D: usize> Mul for Gradient<D> {
    type Output = Gradient<D>;
    #[inline(always)]
    fn mul(self, o: Gradient<D>) -> Gradient<D> {
        let mut out = Gradient::from(self.value * o.value);
        for i in 0..D {
            out.gradient[i] = self.value * o.gradient[i] + o.value * self.gradient[i];
        }
        out
    }
}

impl<const D: usize> Div for Gradient<D> {
    type Output = Gradient<D>;
    #[inline(always)]
    fn div(self, o: Gradient<D>) -> Gradient<D> {
        let r = 1.0 / o.value;
        let mut out = Gradient::from(self.value * r);
        for i in 0..D {
            out.gradient[i] = (self.gradient[i] - out.value * o.gradient[i]) * r;
        }
        out
    }
}

impl<const D: usize> Real for Gradient<D> {
    // As `Hyper`'s: the constant's zero gradient left out, the same bits.
    #[inline(always)]
    fn scale(mut self, c: f64) -> Gradient<D> {
        self.value *= c;
        for g in &mut self.gradient {
            *g *= c;
        }
        self
    }
    #[inline(always)]
    fn div_const(mut self, c: f64) -> Gradient<D> {
        // As `Div`: the value and the gradient times the reciprocal.
        let r = 1.0 / c;
        self.value *= r;
        for g in &mut self.gradient {
            *g *= r;
        }
        self
    }
    #[inline(always)]
    fn shift(mut self, c: f64) -> Gradient<D> {
        self.value += c;
        self
    }
    fn abs(self) -> Gradient<D> {
        if self.value < 0.0 {
            -self
        } else {
            self
        }
    }
    fn sqrt(self) -> Gradient<D> {
        let s = self.value.sqrt();
        let mut out = Gradient::from(s);
        for i in 0..D {
            out.gradient[i] = 0.5 / s * self.gradient[i];
        }
        out
    }
    fn value(self) -> f64 {
        self.value
    }
}
