//! The simultaneous formulation of the timing problem, for interior-point and SQP solvers:
//! the knot accelerations are variables beside the intervals and the free positions, the
//! spline equations are equality constraints, and every limit is a smooth constraint on a few
//! neighbouring variables, so the Jacobian and the Hessian of the Lagrangian are sparse and
//! exact.
//!
//! Variables, in this order (`Layout`):
//!
//! - `h`: the interval times (`n_knots - 1`);
//! - the positions (`Problem::n_positions`): the free knots', knot-major `(n_free, N)`, then
//!   the tolerant via-points' (so `[h; positions]` is the decision vector of the reduced
//!   formulation, `nlp`);
//! - `a`: the interior knot accelerations, knot-major `(n_knots - 2, N)` (the end knots have
//!   zero acceleration; the two extra knots' positions follow from them, `spline`);
//! - `lam_up`, `lam_down`: one velocity certificate auxiliary per interval, joint and side;
//! - with position limits, two position certificate auxiliaries `(b1, b2)` per interval,
//!   joint and side.
//!
//! ConstraintHandling, element by element (each element is a small function of at most
//! `MAX_LOCAL` variables, differentiated to second order by `Hyper`):
//!
//! - continuity of velocity at every interior knot and joint, in units of the joint's
//!   acceleration limit (`= 0`);
//! - per interval and joint: the start velocity over its limit and the jerk over its limit
//!   (both in `[-1, 1]`), and for each side of the velocity limit the certificate that the
//!   quadratic `1 -+ v(s) / VC` is nonnegative on `s` in `[0, 1]` (Lukacs: `p(s) - lam s (1 - s)`
//!   is a nonnegative quadratic, `4 c0 (c2 + lam) - (c1 - lam)^2 >= 0` and `c2 + lam >= 0`);
//! - with position limits, per interval, joint and side: the certificate that the cubic
//!   `p(s) = (upper - q(s)) / span` (or `(q(s) - lower) / span`) is nonnegative on `[0, 1]`,
//!   exactly, between knots too: `p(s) = s sigma1(s) + (1 - s) sigma2(s)` with `sigma1`,
//!   `sigma2` sums of squares (Lukacs for odd degree), each a 2x2 positive semidefinite Gram
//!   matrix. Matching the coefficients leaves two free entries, `b1` and `b2`; the
//!   constraints are `p(0) >= 0`, `det(sigma2) >= 0`, `alpha0 >= 0`, `alpha2 >= 0`,
//!   `det(sigma1) >= 0`, and the bound `b2 >= 0`.
//!
//! The acceleration limits are bounds on `a`. The objective is
//! `(k_T N sum(h) + k_J sum (a_{i+1} - a_i)^2 / h_i) / objective_unit`: the unit (the
//! objective at the start, say) keeps it of order one.

use std::collections::HashMap;

use crate::hyper::{Gradient, Hyper};
use crate::problem::{KnotKind, Problem};
use crate::real::Real;
use crate::trajectory::Trajectory;

/// Most variables an element depends on: the interval between the two extra knots of a
/// path of two via-points, both tolerant, has nine (its interval, the two next to it, two
/// accelerations, the two via positions the extra knots follow, two certificates).
pub const MAX_LOCAL: usize = 9;
type G = Gradient<MAX_LOCAL>;

/// Most outputs of one element.
const MAX_OUT: usize = 6;

/// `$nlp.$method::<D>($args)` with `D` the smallest const size of at least `$count` local
/// variables: forward-mode derivatives cost the number of local variables (second order, its
/// square), so each element is differentiated over as many as it has, not over `MAX_LOCAL`
/// (the Jacobian over 9 for every element took 140 M instructions of a 256 x 7 long-path
/// solve, 109 M sized; callgrind).
macro_rules! by_local_size {
    ($count:expr, $nlp:ident . $method:ident ( $($arg:expr),* )) => {
        match $count {
            0..=4 => $nlp.$method::<4>($($arg),*),
            5 => $nlp.$method::<5>($($arg),*),
            6 => $nlp.$method::<6>($($arg),*),
            7 => $nlp.$method::<7>($($arg),*),
            8 => $nlp.$method::<8>($($arg),*),
            _ => $nlp.$method::<MAX_LOCAL>($($arg),*),
        }
    };
}

/// Where `element_outputs` puts an element's constraint values: kept one by one (the
/// values, the Jacobian, the structure), or summed at once with their multipliers into the
/// element's share of the Lagrangian (the Hessian): that spares each element's Hessian pass
/// an array of `MAX_OUT` second-order values to clear, fill and read back (three solves of
/// the paper's problem at one free knot, callgrind: the Hessian 128 M -> 90 M instructions).
trait Outputs<T> {
    fn put(&mut self, output: usize, value: T);
}

impl<T, const N: usize> Outputs<T> for [T; N] {
    #[inline(always)]
    fn put(&mut self, output: usize, value: T) {
        self[output] = value;
    }
}

/// The sum of an element's outputs' Hessians weighted by their multipliers.
struct Lagrangian<'a, const D: usize> {
    multipliers: &'a [f64],
    sum: Hyper<D>,
}

impl<const D: usize> Outputs<Hyper<D>> for Lagrangian<'_, D> {
    #[inline(always)]
    fn put(&mut self, output: usize, value: Hyper<D>) {
        self.sum.add_hessian_times(self.multipliers[output], &value);
    }
}

/// The Hessian pass's local variables of every size, made once per pass: a variable's
/// gradient (a unit vector) and Hessian (zero) are the same in every element, so each
/// element sets only their values (clearing `D` second-order values per element was most of
/// the 35 M instructions of clearing left in the Hessian's 90 M in those three solves: the
/// Hessian then 57 M).
struct HyperVariables {
    d4: [Hyper<4>; 4],
    d5: [Hyper<5>; 5],
    d6: [Hyper<6>; 6],
    d7: [Hyper<7>; 7],
    d8: [Hyper<8>; 8],
    d9: [Hyper<9>; 9],
}

impl HyperVariables {
    fn new() -> HyperVariables {
        fn unit<const D: usize>() -> [Hyper<D>; D] {
            std::array::from_fn(|p| Hyper::variable(0.0, p))
        }
        HyperVariables { d4: unit(), d5: unit(), d6: unit(), d7: unit(), d8: unit(), d9: unit() }
    }
}

/// `by_local_size`'s view of `HyperVariables`: the variables of size `D`.
trait VariablesOf<const D: usize> {
    fn of_size(&mut self) -> &mut [Hyper<D>; D];
}

macro_rules! variables_of {
    ($($size:literal => $field:ident),*) => {
        $(impl VariablesOf<$size> for HyperVariables {
            #[inline(always)]
            fn of_size(&mut self) -> &mut [Hyper<$size>; $size] {
                &mut self.$field
            }
        })*
    };
}
variables_of!(4 => d4, 5 => d5, 6 => d6, 7 => d7, 8 => d8, 9 => d9);

/// Where a knot's position comes from, in an element's local variables.
#[derive(Debug, Clone, Copy)]
enum Position {
    Given(f64),
    Local(usize),
    /// `given + h^2 a / 6`: an extra knot (`spline`: zero velocity at the end). With a
    /// `base`, the end's position is that local variable instead of `given` (a tolerance
    /// at the end).
    Extra {
        given: f64,
        base: Option<usize>,
        h: usize,
        a: usize,
    },
    /// `given + velocity h + acceleration h^2 / 3 + h^2 a / 6`: an extra knot next to an end
    /// in motion (`ends`; `velocity` is the end velocity with its sign turned at the end).
    MovingExtra {
        given: f64,
        base: Option<usize>,
        velocity: f64,
        acceleration: f64,
        h: usize,
        a: usize,
    },
}

#[derive(Debug, Clone, Copy)]
enum Acceleration {
    Zero,
    /// An end knot's given acceleration (`ends`).
    Given(f64),
    Local(usize),
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    /// At a knot: `h` = [left, right], three positions and accelerations around it.
    Continuity,
    /// On an interval: `h[0]`, positions and accelerations [start, end], `aux` = the two
    /// velocity certificates.
    Interval,
    /// On an interval: as `Interval`, `aux` = `(b1, b2)` of one side of the position limit.
    Position { upper: bool },
}

#[derive(Debug, Clone)]
struct Element {
    kind: Kind,
    joint: usize,
    /// Global index of each local variable.
    vars: Vec<usize>,
    h: [usize; 2],
    q: [Position; 3],
    a: [Acceleration; 3],
    aux: [usize; 2],
    /// First constraint row, and the number of rows.
    row: usize,
    n_out: usize,
    /// `(output, local, Jacobian slot)` of every structural nonzero.
    jacobian: Vec<(usize, usize, usize)>,
    /// `(local, local, Hessian slot)` of every structural nonzero of the lower triangle.
    hessian: Vec<(usize, usize, usize)>,
}

/// Offsets of the variable blocks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    pub n_intervals: usize,
    pub n_joints: usize,
    pub free: usize,
    pub accelerations: usize,
    pub velocity_certificates: usize,
    pub position_certificates: usize,
    pub n_variables: usize,
}

impl Layout {
    fn new(problem: &Problem) -> Layout {
        let (n, nj) = (problem.n_knots(), problem.n_joints());
        let free = n - 1;
        let accelerations = free + problem.n_positions();
        let velocity_certificates = accelerations + (n - 2) * nj;
        let position_certificates = velocity_certificates + 2 * (n - 1) * nj;
        let n_position = if problem.position_limits().is_some() { 4 * (n - 1) * nj } else { 0 };
        Layout {
            n_intervals: n - 1,
            n_joints: nj,
            free,
            accelerations,
            velocity_certificates,
            position_certificates,
            n_variables: position_certificates + n_position,
        }
    }

    /// Length of the decision vector `[h; positions]`.
    pub fn n_decision(&self) -> usize {
        self.accelerations
    }
    fn acceleration(&self, knot: usize, joint: usize) -> usize {
        self.accelerations + (knot - 1) * self.n_joints + joint
    }
    fn lam(&self, interval: usize, joint: usize, up: bool) -> usize {
        let side = if up { 0 } else { self.n_intervals * self.n_joints };
        self.velocity_certificates + side + interval * self.n_joints + joint
    }
    fn beta(&self, interval: usize, joint: usize, upper: bool) -> [usize; 2] {
        let first = self.position_certificates + ((interval * self.n_joints + joint) * 2 + usize::from(!upper)) * 2;
        [first, first + 1]
    }
}

/// The NLP of one problem, its structure computed once.
#[derive(Debug, Clone)]
pub struct SimultaneousNlp {
    problem: Problem,
    layout: Layout,
    elements: Vec<Element>,
    n_constraints: usize,
    constraint_lower: Vec<f64>,
    constraint_upper: Vec<f64>,
    jacobian_rows: Vec<usize>,
    jacobian_cols: Vec<usize>,
    hessian_rows: Vec<usize>,
    hessian_cols: Vec<usize>,
    objective_unit: f64,
}

/// Collects an element's local variables (each global variable once).
struct Locals {
    vars: Vec<usize>,
}

impl Locals {
    fn slot(&mut self, global: usize) -> usize {
        if let Some(i) = self.vars.iter().position(|&g| g == global) {
            return i;
        }
        self.vars.push(global);
        self.vars.len() - 1
    }
}

impl SimultaneousNlp {
    pub fn new(problem: &Problem) -> SimultaneousNlp {
        let layout = Layout::new(problem);
        let (n, nj) = (problem.n_knots(), problem.n_joints());
        let mut elements = Vec::new();
        let mut row = 0;
        let mut lower = Vec::new();
        let mut upper = Vec::new();
        let mut push = |kind: Kind, joint: usize, knots: &[usize], intervals: [usize; 2], aux: &[usize]| {
            let mut locals = Locals { vars: Vec::new() };
            let h = [locals.slot(intervals[0]), locals.slot(intervals[1])];
            let mut q = [Position::Given(0.0); 3];
            let mut a = [Acceleration::Zero; 3];
            for (slot, &k) in knots.iter().enumerate() {
                q[slot] = knot_position(problem, &layout, &mut locals, k, joint);
                a[slot] = if k == 0 || k == n - 1 {
                    end_acceleration(problem, k, joint)
                } else {
                    Acceleration::Local(locals.slot(layout.acceleration(k, joint)))
                };
            }
            let aux = [aux.first().map_or(0, |&g| locals.slot(g)), aux.get(1).map_or(0, |&g| locals.slot(g))];
            let n_out = match kind {
                Kind::Continuity => 1,
                Kind::Interval => 6,
                Kind::Position { .. } => 5,
            };
            assert!(locals.vars.len() <= MAX_LOCAL);
            let element = Element {
                kind,
                joint,
                vars: locals.vars,
                h,
                q,
                a,
                aux,
                row,
                n_out,
                jacobian: Vec::new(),
                hessian: Vec::new(),
            };
            row += n_out;
            let (lo, hi): (&[f64], &[f64]) = match kind {
                Kind::Continuity => (&[0.0], &[0.0]),
                Kind::Interval => (
                    &[-1.0, -1.0, 0.0, 0.0, 0.0, 0.0],
                    &[1.0, 1.0, f64::INFINITY, f64::INFINITY, f64::INFINITY, f64::INFINITY],
                ),
                Kind::Position { .. } => (&[0.0; 5], &[f64::INFINITY; 5]),
            };
            lower.extend_from_slice(lo);
            upper.extend_from_slice(hi);
            elements.push(element);
        };
        for k in 1..n - 1 {
            for j in 0..nj {
                push(Kind::Continuity, j, &[k - 1, k, k + 1], [k - 1, k], &[]);
            }
        }
        for i in 0..n - 1 {
            for j in 0..nj {
                push(Kind::Interval, j, &[i, i + 1], [i, i], &[layout.lam(i, j, true), layout.lam(i, j, false)]);
            }
        }
        if problem.position_limits().is_some() {
            for i in 0..n - 1 {
                for j in 0..nj {
                    for upper in [true, false] {
                        push(Kind::Position { upper }, j, &[i, i + 1], [i, i], &layout.beta(i, j, upper));
                    }
                }
            }
        }
        let mut nlp = SimultaneousNlp {
            problem: problem.clone(),
            layout,
            elements,
            n_constraints: row,
            constraint_lower: lower,
            constraint_upper: upper,
            jacobian_rows: Vec::new(),
            jacobian_cols: Vec::new(),
            hessian_rows: Vec::new(),
            hessian_cols: Vec::new(),
            objective_unit: 1.0,
        };
        nlp.find_structure();
        nlp
    }

    /// The structural nonzeros of every element, found by evaluating it at two points of
    /// pseudo-random values: an entry of a polynomial or rational function that vanishes at
    /// both is zero everywhere (but on a set of measure zero, which fixed points avoid).
    /// Each element in forward mode over its own number of variables (`by_local_size`): over
    /// `MAX_LOCAL` for every element, building the NLP took 204 M of the 2,439 M instructions
    /// of a 256 x 7 long-path solve, 54 M so (callgrind; the same structure, the same end
    /// point to the bit).
    #[allow(clippy::needless_range_loop)] // (local, local) indices of a small matrix
    fn find_structure(&mut self) {
        let mut hessian_slots: HashMap<(usize, usize), usize> = HashMap::new();
        let mut elements = std::mem::take(&mut self.elements);
        for element in &mut elements {
            let (jac, hes) = by_local_size!(element.vars.len(), self.element_structure(element));
            for (o, row) in jac.iter().enumerate().take(element.n_out) {
                for (p, &nonzero) in row.iter().enumerate().take(element.vars.len()) {
                    if nonzero {
                        element.jacobian.push((o, p, self.jacobian_rows.len()));
                        self.jacobian_rows.push(element.row + o);
                        self.jacobian_cols.push(element.vars[p]);
                    }
                }
            }
            for p in 0..element.vars.len() {
                for r in 0..element.vars.len() {
                    let (gp, gr) = (element.vars[p], element.vars[r]);
                    if !hes[p][r] || gp < gr {
                        continue;
                    }
                    let next = hessian_slots.len();
                    let slot = *hessian_slots.entry((gp, gr)).or_insert(next);
                    if slot == self.hessian_rows.len() {
                        self.hessian_rows.push(gp);
                        self.hessian_cols.push(gr);
                    }
                    element.hessian.push((p, r, slot));
                }
            }
        }
        self.elements = elements;
    }

    /// Which outputs of `element` depend on which of its local variables, and which pairs of
    /// them its outputs' and objective's second derivatives join (`find_structure`), in
    /// forward mode over `D` variables (`by_local_size`).
    #[allow(clippy::needless_range_loop)] // (output, local, local) indices of small matrices
    fn element_structure<const D: usize>(
        &self,
        element: &Element,
    ) -> ([[bool; MAX_LOCAL]; MAX_OUT], [[bool; MAX_LOCAL]; MAX_LOCAL]) {
        let count = element.vars.len();
        let mut jac = [[false; MAX_LOCAL]; MAX_OUT];
        let mut hes = [[false; MAX_LOCAL]; MAX_LOCAL];
        for trial in 0..2 {
            let mut x = [Hyper::<D>::from(0.0); D];
            for (i, value) in x.iter_mut().enumerate().take(count) {
                *value = Hyper::variable(0.5 + 0.37 * ((i * 7 + trial * 13 + 3) % 11) as f64 / 11.0, i);
            }
            let mut out = [Hyper::<D>::from(0.0); MAX_OUT];
            let objective = self.element_outputs(element, &x[..count], &mut out);
            for (o, value) in out.iter().enumerate().take(element.n_out) {
                for p in 0..count {
                    jac[o][p] |= value.gradient[p] != 0.0;
                    for r in 0..count {
                        hes[p][r] |= value.second(p, r) != 0.0;
                    }
                }
            }
            for p in 0..count {
                for r in 0..count {
                    hes[p][r] |= objective.second(p, r) != 0.0;
                }
            }
        }
        (jac, hes)
    }

    pub fn layout(&self) -> Layout {
        self.layout
    }
    pub fn problem(&self) -> &Problem {
        &self.problem
    }
    pub fn n_variables(&self) -> usize {
        self.layout.n_variables
    }
    pub fn n_constraints(&self) -> usize {
        self.n_constraints
    }
    /// Constraint bounds: `lower <= g(x) <= upper`.
    pub fn constraint_bounds(&self) -> (&[f64], &[f64]) {
        (&self.constraint_lower, &self.constraint_upper)
    }
    /// The objective is divided by this (default 1).
    pub fn set_objective_unit(&mut self, unit: f64) {
        self.objective_unit = unit;
    }
    pub fn objective_unit(&self) -> f64 {
        self.objective_unit
    }

    /// Variable bounds, with `h >= interval_floor`.
    pub fn variable_bounds(&self, interval_floor: f64) -> (Vec<f64>, Vec<f64>) {
        let l = self.layout;
        let (mut lower, mut upper) = (vec![f64::NEG_INFINITY; l.n_variables], vec![f64::INFINITY; l.n_variables]);
        lower[..l.n_intervals].fill(interval_floor);
        // The tolerant via positions' boxes. The free positions stay unbounded: the position
        // certificates hold them within any position limits (bounds there too changed the
        // interior-point path on free-knot problems with position limits).
        let (low, high) = self.problem.position_bounds();
        let vias = l.free + self.problem.n_free() * l.n_joints;
        let skip = vias - l.free;
        lower[vias..l.accelerations].copy_from_slice(&low[skip..]);
        upper[vias..l.accelerations].copy_from_slice(&high[skip..]);
        let limits = self.problem.max_acceleration();
        for i in l.accelerations..l.velocity_certificates {
            let ac = limits[(i - l.accelerations) % l.n_joints];
            lower[i] = -ac;
            upper[i] = ac;
        }
        lower[l.velocity_certificates..l.position_certificates].fill(0.0);
        for b2 in (l.position_certificates + 1..l.n_variables).step_by(2) {
            lower[b2] = 0.0;
        }
        (lower, upper)
    }

    /// `(rows, cols)` of the constraint Jacobian's structural nonzeros, in the order
    /// `jacobian_values` fills.
    pub fn jacobian_structure(&self) -> (&[usize], &[usize]) {
        (&self.jacobian_rows, &self.jacobian_cols)
    }
    /// `(rows, cols)` (`row >= col`) of the lower triangle of the Lagrangian's Hessian.
    pub fn hessian_structure(&self) -> (&[usize], &[usize]) {
        (&self.hessian_rows, &self.hessian_cols)
    }

    pub fn objective(&self, x: &[f64]) -> f64 {
        let l = self.layout;
        let o = self.problem.objective();
        let mut total = o.time_weight * l.n_joints as f64 * x[..l.n_intervals].iter().sum::<f64>();
        if !o.is_minimum_time() {
            let mut out = [0.0; MAX_OUT];
            for element in self.elements.iter().filter(|e| matches!(e.kind, Kind::Interval)) {
                let local: Vec<f64> = element.vars.iter().map(|&g| x[g]).collect();
                total += self.element_outputs(element, &local, &mut out);
            }
        }
        total / self.objective_unit
    }

    pub fn objective_gradient(&self, x: &[f64], gradient: &mut [f64]) {
        let l = self.layout;
        let o = self.problem.objective();
        gradient.fill(0.0);
        gradient[..l.n_intervals].fill(o.time_weight * l.n_joints as f64 / self.objective_unit);
        if !o.is_minimum_time() {
            let mut out = [G::from(0.0); MAX_OUT];
            for element in self.elements.iter().filter(|e| matches!(e.kind, Kind::Interval)) {
                let local: Vec<G> = element.vars.iter().enumerate().map(|(p, &g)| G::variable(x[g], p)).collect();
                let value = self.element_outputs(element, &local, &mut out);
                for (p, &g) in element.vars.iter().enumerate() {
                    gradient[g] += value.gradient[p] / self.objective_unit;
                }
            }
        }
    }

    /// The constraint vector `g(x)` into `out` (`n_constraints` long).
    pub fn constraints(&self, x: &[f64], out: &mut [f64]) {
        let mut values = [0.0; MAX_OUT];
        let mut local = [0.0; MAX_LOCAL];
        for element in &self.elements {
            for (p, &g) in element.vars.iter().enumerate() {
                local[p] = x[g];
            }
            self.element_outputs(element, &local[..element.vars.len()], &mut values);
            out[element.row..element.row + element.n_out].copy_from_slice(&values[..element.n_out]);
        }
    }

    /// The Jacobian's values at `x`, in the order of `jacobian_structure`.
    pub fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        for element in &self.elements {
            by_local_size!(element.vars.len(), self.set_element_jacobian(element, x, values));
        }
    }

    fn set_element_jacobian<const D: usize>(&self, element: &Element, x: &[f64], values: &mut [f64]) {
        let mut local = [Gradient::<D>::from(0.0); D];
        for (p, &g) in element.vars.iter().enumerate() {
            local[p] = Gradient::variable(x[g], p);
        }
        let mut out = [Gradient::<D>::from(0.0); MAX_OUT];
        self.element_outputs(element, &local[..element.vars.len()], &mut out);
        for &(o, p, slot) in &element.jacobian {
            values[slot] = out[o].gradient[p];
        }
    }

    /// The lower triangle of `obj_factor * Hessian(f) + sum_i lambda_i Hessian(g_i)` at `x`,
    /// in the order of `hessian_structure`.
    pub fn hessian_values(&self, x: &[f64], obj_factor: f64, lambda: &[f64], values: &mut [f64]) {
        values.fill(0.0);
        let objective_weight = obj_factor / self.objective_unit;
        let mut variables = HyperVariables::new();
        for element in &self.elements {
            by_local_size!(
                element.vars.len(),
                self.add_element_hessian(element, x, objective_weight, lambda, values, &mut variables)
            );
        }
    }

    fn add_element_hessian<const D: usize>(
        &self,
        element: &Element,
        x: &[f64],
        objective_weight: f64,
        lambda: &[f64],
        values: &mut [f64],
        variables: &mut HyperVariables,
    ) where
        HyperVariables: VariablesOf<D>,
    {
        let local = variables.of_size();
        for (p, &g) in element.vars.iter().enumerate() {
            local[p].value = x[g];
        }
        let mut lagrangian =
            Lagrangian { multipliers: &lambda[element.row..element.row + element.n_out], sum: Hyper::from(0.0) };
        let objective = self.element_outputs(element, &local[..element.vars.len()], &mut lagrangian);
        lagrangian.sum.add_hessian_times(objective_weight, &objective);
        for &(p, r, slot) in &element.hessian {
            values[slot] += lagrangian.sum.second(p, r);
        }
    }

    /// The element's constraint outputs into `out`, and its share of the objective (before
    /// the unit; only intervals with a jerk weight have one).
    fn element_outputs<T: Real, O: Outputs<T>>(&self, e: &Element, x: &[T], out: &mut O) -> T {
        let j = e.joint;
        let q = |slot: usize| -> T {
            match e.q[slot] {
                Position::Given(v) => T::from(v),
                Position::Local(p) => x[p],
                Position::Extra { given, base, h, a } => {
                    let offset = (x[h] * x[h] * x[a]).div_const(6.0);
                    base.map_or_else(|| offset.shift(given), |p| offset + x[p])
                }
                Position::MovingExtra { given, base, velocity, acceleration, h, a } => {
                    let hh = x[h] * x[h];
                    let offset = x[h].scale(velocity) + hh.scale(acceleration / 3.0) + (hh * x[a]).div_const(6.0);
                    base.map_or_else(|| offset.shift(given), |p| offset + x[p])
                }
            }
        };
        let acc = |slot: usize| -> T {
            match e.a[slot] {
                Acceleration::Zero => T::from(0.0),
                Acceleration::Given(value) => T::from(value),
                Acceleration::Local(p) => x[p],
            }
        };
        let zero = T::from(0.0);
        match e.kind {
            Kind::Continuity => {
                let (hl, hr) = (x[e.h[0]], x[e.h[1]]);
                let (ql, qm, qr) = (q(0), q(1), q(2));
                let (al, am, ar) = (acc(0), acc(1), acc(2));
                let residual =
                    hl * al + (hl + hr).scale(2.0) * am + hr * ar - ((qr - qm) / hr - (qm - ql) / hl).scale(6.0);
                out.put(0, residual.div_const(self.problem.max_acceleration()[j]));
                zero
            }
            Kind::Interval => {
                let h = x[e.h[0]];
                let (q0, q1, a0, a1) = (q(0), q(1), acc(0), acc(1));
                let vc = self.problem.max_velocity()[j];
                let v0 = (q1 - q0) / h - (h * (a0.scale(2.0) + a1)).div_const(6.0);
                out.put(0, v0.div_const(vc));
                out.put(1, (a1 - a0) / h.scale(self.problem.max_jerk()[j]));
                for (side, sign) in [(0usize, 1.0), (1, -1.0)] {
                    let lam = x[e.aux[side]];
                    let c0 = (-v0.scale(sign).div_const(vc)).shift(1.0);
                    let c1 = -(a0.scale(sign) * h).div_const(vc);
                    let c2 = -((a1 - a0).scale(sign) * h).div_const(2.0 * vc);
                    let d = c1 - lam;
                    out.put(2 + 2 * side, c0.scale(4.0) * (c2 + lam) - d * d);
                    out.put(3 + 2 * side, c2 + lam);
                }
                let o = self.problem.objective();
                if o.is_minimum_time() {
                    zero
                } else {
                    let jump = a1 - a0;
                    jump.scale(o.jerk_weight) * jump / h
                }
            }
            Kind::Position { upper } => {
                let limits = self.problem.position_limits().expect("position elements exist only with limits");
                let (low, high) = (limits.lower[j], limits.upper[j]);
                let span = high - low;
                let h = x[e.h[0]];
                let (q0, q1, a0, a1) = (q(0), q(1), acc(0), acc(1));
                let hh = h * h;
                // q(s) = Q0 + Q1 s + Q2 s^2 + Q3 s^3 on the interval, s in [0, 1].
                let big_q1 = (q1 - q0) - (hh * (a0.scale(2.0) + a1)).div_const(6.0);
                let big_q2 = (a0 * hh).div_const(2.0);
                let big_q3 = (hh * (a1 - a0)).div_const(6.0);
                let (p0, p1, p2, p3) = if upper {
                    (
                        (-q0).shift(high).div_const(span),
                        (-big_q1).div_const(span),
                        (-big_q2).div_const(span),
                        (-big_q3).div_const(span),
                    )
                } else {
                    (
                        q0.shift(-low).div_const(span),
                        big_q1.div_const(span),
                        big_q2.div_const(span),
                        big_q3.div_const(span),
                    )
                };
                let (b1, b2) = (x[e.aux[0]], x[e.aux[1]]);
                let alpha0 = p1 + p0 - b1.scale(2.0);
                let alpha2 = p3 + b2;
                let alpha1 = (p2 + b1.scale(2.0) - b2).div_const(2.0);
                out.put(0, p0);
                out.put(1, p0 * b2 - b1 * b1);
                out.put(2, alpha0);
                out.put(3, alpha2);
                out.put(4, alpha0 * alpha2 - alpha1 * alpha1);
                zero
            }
        }
    }

    /// The full variable vector at the decision vector `z = [h; free]` (`free` may be empty
    /// for the default free positions): the spline's knot accelerations, each velocity
    /// certificate at the value that best certifies it, and each position certificate at
    /// the best of a grid (`certify_cubic`). Returns `None` where the spline at `z` is not
    /// finite.
    pub fn start(&self, z: &[f64]) -> Option<Vec<f64>> {
        let l = self.layout;
        let (h, free) = z.split_at(l.n_intervals);
        let free_positions: Vec<f64> = if free.is_empty() && self.problem.n_positions() > 0 {
            self.problem.default_positions()
        } else {
            free.to_vec()
        };
        let trajectory = Trajectory::new(&self.problem, h, &free_positions).ok()?;
        let (q, a) = (trajectory.knot_positions(), trajectory.knot_accelerations());
        let (n, nj) = (self.problem.n_knots(), l.n_joints);
        let mut x = vec![0.0; l.n_variables];
        x[..l.n_intervals].copy_from_slice(h);
        x[l.free..l.accelerations].copy_from_slice(&free_positions);
        x[l.accelerations..l.velocity_certificates].copy_from_slice(&a[nj..(n - 1) * nj]);
        for i in 0..n - 1 {
            for j in 0..nj {
                let (q0, q1, a0, a1) = (q[i * nj + j], q[(i + 1) * nj + j], a[i * nj + j], a[(i + 1) * nj + j]);
                let vc = self.problem.max_velocity()[j];
                let v0 = (q1 - q0) / h[i] - h[i] * (2.0 * a0 + a1) / 6.0;
                for up in [true, false] {
                    let sign = if up { 1.0 } else { -1.0 };
                    let c0 = 1.0 - sign * v0 / vc;
                    let c1 = -sign * a0 * h[i] / vc;
                    x[l.lam(i, j, up)] = (c1 + 2.0 * c0).max(0.0);
                }
                if let Some(limits) = self.problem.position_limits() {
                    let (low, high) = (limits.lower[j], limits.upper[j]);
                    let span = high - low;
                    let hh = h[i] * h[i];
                    let coefficients =
                        [q0, (q1 - q0) - hh * (2.0 * a0 + a1) / 6.0, a0 * hh / 2.0, hh * (a1 - a0) / 6.0];
                    for upper in [true, false] {
                        let p = if upper {
                            [
                                (high - q0) / span,
                                -coefficients[1] / span,
                                -coefficients[2] / span,
                                -coefficients[3] / span,
                            ]
                        } else {
                            [(q0 - low) / span, coefficients[1] / span, coefficients[2] / span, coefficients[3] / span]
                        };
                        let [b1, b2] = l.beta(i, j, upper);
                        let (c1, c2) = certify_cubic(p);
                        x[b1] = c1;
                        x[b2] = c2;
                    }
                }
            }
        }
        Some(x)
    }
}

/// `(b1, b2)` that make the certificate of `p(s) = p0 + p1 s + p2 s^2 + p3 s^3 >= 0` on
/// `[0, 1]` hold with the largest margin on a grid (the smallest of the five constraints,
/// each relative to the size of `p`): a start for the solver, which then moves them.
pub fn certify_cubic(p: [f64; 4]) -> (f64, f64) {
    let size = p.iter().fold(0.0_f64, |m, c| m.max(c.abs())).max(1e-12);
    let margin = |b1: f64, b2: f64| {
        let alpha0 = p[1] + p[0] - 2.0 * b1;
        let alpha2 = p[3] + b2;
        let alpha1 = (p[2] + 2.0 * b1 - b2) / 2.0;
        let terms = [
            p[0] / size,
            (p[0] * b2 - b1 * b1) / (size * size),
            alpha0 / size,
            alpha2 / size,
            (alpha0 * alpha2 - alpha1 * alpha1) / (size * size),
        ];
        terms.iter().fold(f64::INFINITY, |m, &t| m.min(t))
    };
    const STEPS: usize = 24;
    let mut best = (0.0, size, f64::NEG_INFINITY);
    // b2 in [0, 4 size], b1 in [-2 size, 2 size]; then a finer grid around the best.
    let (mut b1_range, mut b2_range) = ((-2.0 * size, 2.0 * size), (0.0, 4.0 * size));
    for _ in 0..3 {
        for s in 0..=STEPS {
            let b2 = b2_range.0 + (b2_range.1 - b2_range.0) * s as f64 / STEPS as f64;
            for r in 0..=STEPS {
                let b1 = b1_range.0 + (b1_range.1 - b1_range.0) * r as f64 / STEPS as f64;
                let m = margin(b1, b2);
                if m > best.2 {
                    best = (b1, b2, m);
                }
            }
        }
        let (w1, w2) = ((b1_range.1 - b1_range.0) / STEPS as f64, (b2_range.1 - b2_range.0) / STEPS as f64);
        b1_range = (best.0 - 2.0 * w1, best.0 + 2.0 * w1);
        b2_range = ((best.1 - 2.0 * w2).max(0.0), best.1 + 2.0 * w2);
    }
    (best.0, best.1)
}

/// Where knot `k`'s position of `joint` comes from.
fn knot_position(problem: &Problem, layout: &Layout, locals: &mut Locals, k: usize, joint: usize) -> Position {
    let (n, m, nj) = (problem.n_knots(), problem.n_points(), layout.n_joints);
    let waypoints = problem.joint_waypoints(joint);
    // The global variable of via-point v's position of this joint, where it has a tolerance.
    let tolerant = |v: usize| {
        let entries = problem.tolerant_entries();
        entries.binary_search(&(v * nj + joint)).ok().map(|e| layout.free + problem.n_free() * nj + e)
    };
    match problem.knot_kinds()[k] {
        KnotKind::Via(v) => match tolerant(v) {
            Some(g) => Position::Local(locals.slot(g)),
            None => Position::Given(waypoints[v]),
        },
        KnotKind::Free(f) => Position::Local(locals.slot(layout.free + f * nj + joint)),
        KnotKind::Extra => {
            let (point, interval) = if k == 1 { (0, 0) } else { (m - 1, n - 2) };
            let given = waypoints[point];
            let (h, a) = (locals.slot(interval), locals.slot(layout.acceleration(k, joint)));
            let base = tolerant(point).map(|g| locals.slot(g));
            match problem.end_states() {
                None => Position::Extra { given, base, h, a },
                Some(ends) if k == 1 => Position::MovingExtra {
                    given,
                    base,
                    velocity: ends.start_velocity[joint],
                    acceleration: ends.start_acceleration[joint],
                    h,
                    a,
                },
                Some(ends) => Position::MovingExtra {
                    given,
                    base,
                    velocity: -ends.end_velocity[joint],
                    acceleration: ends.end_acceleration[joint],
                    h,
                    a,
                },
            }
        }
    }
}

/// The acceleration of end knot `k` (0 or `n - 1`) of `joint`: zero at rest, else given.
fn end_acceleration(problem: &Problem, k: usize, joint: usize) -> Acceleration {
    match problem.end_states() {
        None => Acceleration::Zero,
        Some(ends) if k == 0 => Acceleration::Given(ends.start_acceleration[joint]),
        Some(ends) => Acceleration::Given(ends.end_acceleration[joint]),
    }
}

/// The formulation as the interior-point method sees it: with the interval floor of its
/// variable bounds, in the variables `y = x / scale` (all ones for the formulation's own;
/// `variable_scale` for variables of order one: unscaled, the accelerations, in joint units
/// per second squared, are one to three orders of magnitude larger than the intervals, and
/// their curvature that much smaller than the inertia correction's `delta_w I`).
pub struct BoundedNlp<'a> {
    pub nlp: &'a SimultaneousNlp,
    pub interval_floor: f64,
    pub scale: Vec<f64>,
}

impl BoundedNlp<'_> {
    /// `x` of the scaled variables `y`.
    pub fn unscaled(&self, y: &[f64]) -> Vec<f64> {
        y.iter().zip(&self.scale).map(|(y, s)| y * s).collect()
    }
    /// The scaled variables `y` of `x`.
    pub fn scaled(&self, x: &[f64]) -> Vec<f64> {
        x.iter().zip(&self.scale).map(|(x, s)| x / s).collect()
    }
}

impl SimultaneousNlp {
    /// A natural size of each variable: the mean interval for the intervals, the distance a
    /// joint moves at its velocity limit in a mean interval for its free positions, the
    /// acceleration limit for its accelerations, and one for the certificates' auxiliaries
    /// (dimensionless already).
    pub fn variable_scale(&self, mean_interval: f64) -> Vec<f64> {
        let l = self.layout;
        let mut scale = vec![1.0; l.n_variables];
        scale[..l.n_intervals].fill(mean_interval);
        let joints = (0..self.problem.n_free() * l.n_joints)
            .map(|k| k % l.n_joints)
            .chain(self.problem.tolerant_entries().iter().map(|&e| e % l.n_joints));
        for (s, j) in scale[l.free..l.accelerations].iter_mut().zip(joints) {
            *s = self.problem.max_velocity()[j] * mean_interval;
        }
        for (k, s) in scale[l.accelerations..l.velocity_certificates].iter_mut().enumerate() {
            *s = self.problem.max_acceleration()[k % l.n_joints];
        }
        scale
    }
}

impl crate::interior::Nlp for BoundedNlp<'_> {
    fn n_variables(&self) -> usize {
        self.nlp.n_variables()
    }
    fn n_constraints(&self) -> usize {
        self.nlp.n_constraints()
    }
    fn variable_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let (lower, upper) = self.nlp.variable_bounds(self.interval_floor);
        (self.scaled(&lower), self.scaled(&upper))
    }
    fn constraint_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let (lower, upper) = self.nlp.constraint_bounds();
        (lower.to_vec(), upper.to_vec())
    }
    fn objective(&self, y: &[f64]) -> f64 {
        self.nlp.objective(&self.unscaled(y))
    }
    fn gradient(&self, y: &[f64], out: &mut [f64]) {
        self.nlp.objective_gradient(&self.unscaled(y), out);
        for (g, s) in out.iter_mut().zip(&self.scale) {
            *g *= s;
        }
    }
    fn constraints(&self, y: &[f64], out: &mut [f64]) {
        self.nlp.constraints(&self.unscaled(y), out)
    }
    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        let (rows, cols) = self.nlp.jacobian_structure();
        (rows.to_vec(), cols.to_vec())
    }
    fn jacobian_values(&self, y: &[f64], out: &mut [f64]) {
        self.nlp.jacobian_values(&self.unscaled(y), out);
        for (v, &c) in out.iter_mut().zip(&self.nlp.jacobian_cols) {
            *v *= self.scale[c];
        }
    }
    fn hessian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        let (rows, cols) = self.nlp.hessian_structure();
        (rows.to_vec(), cols.to_vec())
    }
    fn hessian_values(&self, y: &[f64], obj_factor: f64, lambda: &[f64], out: &mut [f64]) {
        self.nlp.hessian_values(&self.unscaled(y), obj_factor, lambda, out);
        for (v, (&r, &c)) in out.iter_mut().zip(self.nlp.hessian_rows.iter().zip(&self.nlp.hessian_cols)) {
            *v *= self.scale[r] * self.scale[c];
        }
    }
}
