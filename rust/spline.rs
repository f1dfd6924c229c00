//! The clamped cubic spline of one joint through its via-points, with the two extra knots of
//! the spec, solved as a tridiagonal system in the interior knot accelerations.
//!
//! Knots are 0-based here: `0..n` (`n = m + 2` for the paper's spline, more with free
//! knots). Knot 1 and knot `n - 2` are the extra knots; the others carry given positions (the
//! via-points and, with free knots, the free positions) in order. Their positions are
//! `q[k] = c[k] + g[k] * a[k]`, where `c[k]` is the given position (for the extra knots, the
//! neighbouring end point) and `g[k]` is zero except at the extra knots, where the zero end
//! velocity gives `g[1] = h[0]^2 / 6` and `g[n-2] = h[n-2]^2 / 6`. Substituting this into the
//! velocity-continuity equations at knots `1..n-1` keeps the system tridiagonal, and its
//! matrix depends on the intervals only, so one factorisation serves every joint.
//!
//! A leaf kernel: it sees slices (the knot-major constants `c` and their differences), not
//! the `Problem` they come from. Generic over the number type, constants included, so that
//! dual numbers carry derivatives along the intervals and along the free positions.

use crate::real::Real;

/// The differences `c[k + 1] - c[k]` of knot-major constants (`n_knots * N` in, one row less
/// out): the right-hand side of the spline system is made of these.
#[inline]
pub fn knot_differences<T: Real>(n_joints: usize, constants: &[T], differences: &mut [T]) {
    for (d, (&next, &here)) in differences.iter_mut().zip(constants[n_joints..].iter().zip(constants)) {
        *d = next - here;
    }
}

/// Factorised tridiagonal system for one set of intervals, and its scratch buffers.
/// Sized once per problem; `factor` and `solve` never allocate. Generic over the number type
/// (`f64`, or `real::Dual` for exact derivatives).
#[derive(Debug, Clone)]
pub struct SplineSystem<T: Real = f64> {
    n_points: usize,
    /// Sub-diagonal of the system, row r = unknown a[r + 1].
    lower: Vec<T>,
    upper: Vec<T>,
    /// Thomas elimination factors and reciprocal pivots.
    factor: Vec<T>,
    inv_pivot: Vec<T>,
    /// Reciprocal intervals, reused by the right-hand side.
    inv_h: Vec<T>,
}

impl<T: Real> SplineSystem<T> {
    /// For `n_knots` knots (`n_knots - 2` unknown accelerations, `n_knots - 1` intervals).
    pub fn new(n_knots: usize) -> SplineSystem<T> {
        let n_points = n_knots - 2;
        let unknowns = n_points; // a[1] .. a[n-2]
        let zeros = |len| vec![T::from(0.0); len];
        SplineSystem {
            n_points,
            lower: zeros(unknowns),
            upper: zeros(unknowns),
            factor: zeros(unknowns),
            inv_pivot: zeros(unknowns),
            inv_h: zeros(n_points + 1),
        }
    }

    /// Builds and factorises the matrix for intervals `h` (length `m + 1`, all positive).
    pub fn factor(&mut self, h: &[T]) {
        let m = self.n_points;
        let n = m + 2;
        debug_assert_eq!(h.len(), n - 1);
        let (zero, one, two, six) = (T::from(0.0), T::from(1.0), T::from(2.0), T::from(6.0));
        for (inv, &hi) in self.inv_h.iter_mut().zip(h) {
            *inv = one / hi;
        }
        let g_first = h[0] * h[0] / six;
        let g_last = h[n - 2] * h[n - 2] / six;
        let g = |k: usize| -> T {
            if k == 1 {
                g_first
            } else if k == n - 2 {
                g_last
            } else {
                zero
            }
        };
        // Row r is the continuity equation at knot k = r + 1:
        //   (h[k-1] - 6 g[k-1]/h[k-1]) a[k-1] + (2(h[k-1]+h[k]) + 6 g[k](1/h[k-1]+1/h[k])) a[k]
        //   + (h[k] - 6 g[k+1]/h[k]) a[k+1] = 6 [(c[k+1]-c[k])/h[k] - (c[k]-c[k-1])/h[k-1]]
        // with a[0] = a[n-1] = 0 dropping the first sub- and last super-diagonal entry.
        // Thomas elimination with the pivots as ratios of leading principal minors,
        // `pivot[r] = D[r] / D[r-1]` with `D[r] = diag[r] D[r-1] - lower[r] upper[r-1] D[r-2]`:
        // the recurrence has no division, so the reciprocal pivots are off its dependency
        // chain and the CPU overlaps them (the direct form waits on one division per row).
        // The minors are rescaled together when they grow or shrink, which leaves every
        // ratio unchanged.
        self.factor[0] = zero;
        let (mut minor_before, mut minor) = (one, zero);
        for r in 0..m {
            let k = r + 1;
            let (hl, hr) = (h[k - 1], h[k]);
            let (il, ir) = (self.inv_h[k - 1], self.inv_h[k]);
            let diag = two * (hl + hr) + six * g(k) * (il + ir);
            self.lower[r] = if r > 0 { hl - six * g(k - 1) * il } else { zero };
            self.upper[r] = if r + 1 < m { hr - six * g(k + 1) * ir } else { zero };
            let next = if r == 0 { diag } else { diag * minor - self.lower[r] * self.upper[r - 1] * minor_before };
            let previous = if r == 0 { one } else { minor };
            self.inv_pivot[r] = previous / next;
            if r > 0 {
                self.factor[r] = self.lower[r] * self.inv_pivot[r - 1];
            }
            (minor_before, minor) = (previous, next);
            let size = minor.abs().value();
            if !(1e-100..=1e100).contains(&size) {
                let rescale = T::from(1.0 / size);
                (minor_before, minor) = (minor_before * rescale, minor * rescale);
            }
        }
    }

    /// `1 / h` of the intervals last factorised.
    pub fn inverse_intervals(&self) -> &[T] {
        &self.inv_h
    }

    /// Solves every joint at once, knot-major: `positions[k * N + j]` and
    /// `accelerations[k * N + j]` for knot k of joint j (`n_knots * N` each). The joints share
    /// the factorised matrix, so each elimination step runs across all joints in one inner
    /// loop: the joints' recurrences are independent, and running them side by side lets the
    /// CPU overlap (and vectorise) what would otherwise be one serial chain per joint
    /// (BENCHMARKS.md, profile-driven history).
    /// `factor` must have been called with the same `h`; `constants` are the knot-major
    /// constant parts of the knot positions and `differences` theirs (`knot_differences`).
    pub fn solve(
        &self,
        n_joints: usize,
        (constants, differences): (&[T], &[T]),
        h: &[T],
        positions: &mut [T],
        accelerations: &mut [T],
    ) {
        self.solve_accelerations(n_joints, differences, accelerations);
        knot_positions(n_joints, constants, h, accelerations, positions);
    }

    /// The knot accelerations alone (what acceleration and jerk peaks need), knot-major.
    /// `differences` are `c[k + 1] - c[k]`, knot-major (`knot_differences`).
    pub fn solve_accelerations(&self, n_joints: usize, differences: &[T], accelerations: &mut [T]) {
        let nj = n_joints;
        let m = self.n_points;
        let n = m + 2;
        debug_assert_eq!(accelerations.len(), n * nj);
        debug_assert_eq!(differences.len(), (n - 1) * nj);
        let d = differences;
        // Rows as exact chunks, columns zipped: the loops carry no bounds checks. Row 0 and
        // row n-1 are a[0] = a[n-1] = 0.
        let (zero, six) = (T::from(0.0), T::from(6.0));
        let (first, inner) = accelerations.split_at_mut(nj);
        first.fill(zero);
        // Forward sweep, building the right-hand side 6 (d[k]/h[k] - d[k-1]/h[k-1]) on the fly.
        let d_rows = d.chunks_exact(nj);
        let mut previous: &[T] = first;
        let sweep = inner
            .chunks_exact_mut(nj)
            .zip(d_rows.clone().zip(d_rows.skip(1)))
            .zip(self.inv_h.windows(2))
            .zip(&self.factor);
        for (((row, (left, right)), inv), &f) in sweep.take(m) {
            let (il, ir) = (six * inv[0], six * inv[1]);
            for (((out, &p), &l), &r) in row.iter_mut().zip(previous).zip(left).zip(right) {
                // f is zero in row 0, whose previous row is a[0] = 0.
                *out = r * ir - l * il - f * p;
            }
            previous = row;
        }
        // Back substitution from the last row, a[n-1] = 0 (upper[m - 1] = 0 meets it).
        let mut rows = accelerations.chunks_exact_mut(nj).rev();
        let Some(last) = rows.next() else { return };
        last.fill(zero);
        let mut next: &[T] = last;
        for ((row, &u), &p) in rows.take(m).zip(self.upper.iter().rev()).zip(self.inv_pivot.iter().rev()) {
            for (out, &x) in row.iter_mut().zip(next) {
                *out = (*out - u * x) * p;
            }
            next = row;
        }
    }
}

/// Knot positions from the knot accelerations: the via-points, and the two extra knots
/// `q[1] = q[0] + h[0]^2 a[1] / 6` and `q[n-2] = q[n-1] + h[n-2]^2 a[n-2] / 6` (zero end
/// velocity). Knot-major, like the accelerations and the constants.
pub fn knot_positions<T: Real>(n_joints: usize, constants: &[T], h: &[T], accelerations: &[T], positions: &mut [T]) {
    let nj = n_joints;
    let n = h.len() + 1;
    for (q, &c) in positions.iter_mut().zip(constants) {
        *q = c;
    }
    let six = T::from(6.0);
    let (g_first, g_last) = (h[0] * h[0] / six, h[n - 2] * h[n - 2] / six);
    for j in 0..nj {
        positions[nj + j] += g_first * accelerations[nj + j];
        positions[(n - 2) * nj + j] += g_last * accelerations[(n - 2) * nj + j];
    }
}

/// Copies joint j out of a knot-major array into `out` (`n_knots` long).
#[inline]
pub fn gather_joint<T: Copy>(knot_major: &[T], n_joints: usize, joint: usize, out: &mut [T]) {
    for (k, value) in out.iter_mut().enumerate() {
        *value = knot_major[k * n_joints + joint];
    }
}
