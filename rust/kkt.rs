//! The sparse symmetric indefinite factorization of the interior-point method's Newton
//! (KKT) matrices: faer's approximate minimum degree ordering and symbolic analysis,
//! computed once per sparsity pattern, then an up-looking LDL^T (faer's simplicial one,
//! operation for operation, with each row's pattern kept from the analysis), with the
//! inertia read off the pivots' signs, and faer's triangular solves.
//!
//! The matrix is `[[H, J^T], [J, -D]]` with `H` (the primal block) to be positive definite
//! on the null space of `J` and `D` positive: its inertia must then be `(n, m, 0)`. By
//! default every pivot must have its row's sign (`InertiaTest::Signs`); one of the wrong
//! sign (or zero) fails the factorization, which stops there, and the caller regularizes
//! `H` further and factors again (IPOPT's inertia correction, without a pivoting solver:
//! with the primal regularization large enough the matrix is quasi-definite, which LDL^T
//! factors stably in any symmetric order). `InertiaTest::Count` asks for the inertia
//! itself, whatever rows the negative pivots fall on (BENCHMARKS.md, "Session 16").
//!
//! For the simultaneous formulation AMD finds the structure the issue asks a solver to
//! exploit: every joint's variables are a banded chain in time, coupled to the other joints
//! only through the interval times, and each interval only to its neighbours, so the factor
//! stays banded: 3.2-4.9 flops per entry of L from the paper's problem at one free knot per
//! interval (494 rows) to a 256 x 7 long path (18,233 rows, 107,261 entries). faer's
//! supernodal LDL^T, whose dense kernels pay only on denser factors (faer's own rule: above
//! 40 flops per entry), measured 2.8 times slower on the 128 x 6 long path (criterion, the
//! `native long path` bench with each factorization forced, a variant not kept: 616 ms
//! against 218 ms), so the simplicial one is kept. Its numeric factorization finds each
//! row's pattern again by walking the elimination tree; with the patterns kept (`reach`)
//! the same factor costs 124 K -> 70 K instructions a factorization at 494 rows and 14.0 M
//! -> 10.6 M at 18,233 (callgrind, values gathered included), 2.70 -> 1.55 ms in the `kkt
//! factor` bench (criterion medians, side by side). `factor_with_faer` stays as the
//! reference, tested to the bit. An inner loop without bounds checks saved 2% of a long
//! path's instructions more: not worth `unsafe`.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::linalg::amd;
use faer::sparse::linalg::cholesky::simplicial;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par};

/// A symmetric pattern (upper triangle, given as `(row, col)` pairs with `row <= col`,
/// duplicates allowed: their values are summed), ordered and analysed once.
pub struct KktFactor {
    n: usize,
    /// Column pointers and row indices of the permuted upper triangle.
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// For each input entry, its position in the permuted values.
    position: Vec<usize>,
    /// `perm[new] = old`.
    perm: Vec<usize>,
    signs: Vec<i8>,
    /// How many pivots must be negative (the constraint rows).
    n_negative: usize,
    symbolic: simplicial::SymbolicSimplicialCholesky<usize>,
    /// Row `k` of L, as the numeric factorization visits it: the columns `j` of its
    /// off-diagonal entries, in faer's order (`row_pattern`), and where each entry goes in
    /// `l_values`; row `k` is `reach[reach_ptr[k]..reach_ptr[k + 1]]`.
    reach_ptr: Vec<usize>,
    reach: Vec<(usize, usize)>,
    values: Vec<f64>,
    l_values: Vec<f64>,
    stack: MemBuffer,
    solve_stack: MemBuffer,
    work: Vec<f64>,
}

impl Clone for KktFactor {
    /// The same ordered pattern, with scratch buffers of its own (faer's `MemBuffer`s are not
    /// `Clone`): what a solve of a portfolio copies instead of ordering the pattern again.
    fn clone(&self) -> KktFactor {
        KktFactor {
            n: self.n,
            col_ptr: self.col_ptr.clone(),
            row_idx: self.row_idx.clone(),
            position: self.position.clone(),
            perm: self.perm.clone(),
            signs: self.signs.clone(),
            n_negative: self.n_negative,
            symbolic: self.symbolic.clone(),
            reach_ptr: self.reach_ptr.clone(),
            reach: self.reach.clone(),
            values: self.values.clone(),
            l_values: self.l_values.clone(),
            stack: MemBuffer::new(simplicial::factorize_simplicial_numeric_ldlt_scratch::<usize, f64>(self.n)),
            solve_stack: MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(1)),
            work: self.work.clone(),
        }
    }
}

/// How `KktFactor::factor` judges a factorization's inertia.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InertiaTest {
    /// Every pivot has its row's sign (positive on the primal rows, negative on the
    /// constraint rows): the matrix is quasi-definite in this order. Stricter than the
    /// inertia: a pivot of the other sign asks for more primal regularization even where
    /// the inertia is right.
    Signs,
    /// As many negative pivots as constraint rows, and none zero: the inertia itself
    /// (Sylvester's law holds for any LDL^T with 1x1 pivots), whatever row each falls on.
    Count,
}

impl InertiaTest {
    pub const NAMES: &'static str = "'signs', 'count'";
    pub fn from_name(name: &str) -> crate::Result<InertiaTest> {
        match name {
            "signs" => Ok(InertiaTest::Signs),
            "count" => Ok(InertiaTest::Count),
            _ => Err(crate::HstrajError::unknown_name("inertia", InertiaTest::NAMES, name)),
        }
    }
}

/// The outcome of a numeric factorization.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inertia {
    /// The pivots passed the `InertiaTest` asked for.
    Correct,
    /// A pivot had the wrong sign or was zero (or a value was not finite).
    Wrong,
}

impl KktFactor {
    /// `entries` are the `(row, col)` of the upper triangle; `positive` is the number of
    /// leading rows whose pivots must be positive (the rest negative). `None` where faer
    /// refuses the pattern (too large for its index type).
    pub fn new(n: usize, entries: &[(usize, usize)], positive: usize) -> Option<KktFactor> {
        // Upper-triangle CSC of the unpermuted pattern, for AMD.
        let (col_ptr, row_idx, _) = compress(n, entries.iter().copied());
        let symbolic = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let (mut perm, mut perm_inv) = (vec![0usize; n], vec![0usize; n]);
        let mut buffer = MemBuffer::new(amd::order_scratch::<usize>(n, row_idx.len()));
        amd::order(&mut perm, &mut perm_inv, symbolic, amd::Control::default(), MemStack::new(&mut buffer)).ok()?;
        // The permuted upper triangle: entry (r, c) moves to (min, max) of the new indices.
        let moved = entries.iter().map(|&(r, c)| {
            let (a, b) = (perm_inv[r], perm_inv[c]);
            (a.min(b), a.max(b))
        });
        let (col_ptr, row_idx, position) = compress(n, moved);
        let pattern = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let mut etree = vec![0isize; n];
        let mut col_counts = vec![0usize; n];
        let mut buffer = MemBuffer::new(simplicial::prefactorize_symbolic_cholesky_scratch::<usize>(n, row_idx.len()));
        let etree_ref = simplicial::prefactorize_symbolic_cholesky(
            &mut etree,
            &mut col_counts,
            pattern,
            MemStack::new(&mut buffer),
        );
        let mut buffer = MemBuffer::new(simplicial::factorize_simplicial_symbolic_cholesky_scratch::<usize>(n));
        let symbolic = simplicial::factorize_simplicial_symbolic_cholesky(
            pattern,
            etree_ref,
            &col_counts,
            MemStack::new(&mut buffer),
        )
        .ok()?;
        let signs = perm.iter().map(|&old| if old < positive { 1 } else { -1 }).collect();
        let (reach_ptr, reach) = row_pattern(n, &col_ptr, &row_idx, &etree, symbolic.col_ptr());
        let l_values = vec![0.0; symbolic.len_val()];
        let stack = MemBuffer::new(simplicial::factorize_simplicial_numeric_ldlt_scratch::<usize, f64>(n));
        let solve_stack = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1));
        Some(KktFactor {
            n,
            values: vec![0.0; row_idx.len()],
            col_ptr,
            row_idx,
            position,
            perm,
            signs,
            n_negative: n - positive,
            symbolic,
            reach_ptr,
            reach,
            l_values,
            stack,
            solve_stack,
            work: vec![0.0; n],
        })
    }

    /// Entries of the factor L (a measure of the fill).
    pub fn factor_entries(&self) -> usize {
        self.symbolic.len_val()
    }

    /// Factors the matrix whose input entries have values `values` (in the order given to
    /// `new`; duplicates summed), its inertia judged by `test`.
    pub fn factor(&mut self, values: &[f64], test: InertiaTest) -> Inertia {
        if self.gather(values) && self.factor_numeric(test) {
            Inertia::Correct
        } else {
            Inertia::Wrong
        }
    }

    /// As `factor` with `InertiaTest::Signs`, by faer's own numeric factorization: the
    /// reference `factor` is tested and measured against (the same L to the bit: this
    /// module's tests; the `kkt factor` bench).
    pub fn factor_with_faer(&mut self, values: &[f64]) -> Inertia {
        if !self.gather(values) {
            return Inertia::Wrong;
        }
        let matrix = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx),
            &self.values,
        );
        let regularization = LdltRegularization {
            dynamic_regularization_signs: Some(&self.signs),
            // Only the signs are checked: a pivot of the wrong sign (or zero) is counted. (Its
            // replacement value does not matter: the factorization is then discarded.)
            dynamic_regularization_delta: 1.0,
            dynamic_regularization_epsilon: 0.0,
        };
        match simplicial::factorize_simplicial_numeric_ldlt(
            &mut self.l_values,
            matrix,
            regularization,
            &self.symbolic,
            MemStack::new(&mut self.stack),
        ) {
            Ok(info) if info.dynamic_regularization_count == 0 => Inertia::Correct,
            _ => Inertia::Wrong,
        }
    }

    /// The factor's values (each column's pivot first, then its entries below the diagonal,
    /// in faer's layout), for comparing two factorizations.
    pub fn factor_values(&self) -> &[f64] {
        &self.l_values
    }

    /// The input values summed into the permuted upper triangle; false where one is not finite.
    fn gather(&mut self, values: &[f64]) -> bool {
        self.values.fill(0.0);
        for (&p, &v) in self.position.iter().zip(values) {
            self.values[p] += v;
        }
        self.values.iter().all(|v| v.is_finite())
    }

    /// The up-looking LDL^T of faer's simplicial factorization (Davis's LDL), operation for
    /// operation, so that L is the same to the bit, with each row's pattern read from
    /// `reach` instead of found again by walking the elimination tree (the module's note).
    /// Whether the pivots pass `test` (`Signs`: each has its row's sign, as faer's dynamic
    /// regularization with `epsilon` 0 checks them) and are finite. It stops at the first
    /// that fails (with `Count`, the first negative pivot beyond the number asked for, or
    /// positive beyond theirs): the factorization is then discarded, and the retries of the
    /// inertia correction are more than half of all factorizations (2.4 an iteration on the
    /// paper's problem).
    fn factor_numeric(&mut self, test: InertiaTest) -> bool {
        let l_col_ptr = self.symbolic.col_ptr();
        let l_row_idx = self.symbolic.row_idx();
        let l = &mut self.l_values;
        let x = &mut self.work;
        x.fill(0.0);
        let (mut negative_left, mut positive_left) = (self.n_negative, self.n - self.n_negative);
        for k in 0..self.n {
            let column = self.col_ptr[k]..self.col_ptr[k + 1];
            for (&i, &value) in self.row_idx[column.clone()].iter().zip(&self.values[column]) {
                x[i] += value;
            }
            let mut d = x[k];
            x[k] = 0.0;
            for &(j, slot) in &self.reach[self.reach_ptr[k]..self.reach_ptr[k + 1]] {
                let j_start = l_col_ptr[j];
                let xj = x[j];
                x[j] = 0.0;
                let lkj = xj * (1.0 / l[j_start]);
                for (&i, &lij) in l_row_idx[j_start + 1..slot].iter().zip(&l[j_start + 1..slot]) {
                    x[i] -= lij * xj;
                }
                d -= lkj * xj;
                l[slot] = lkj;
            }
            let passes = match test {
                InertiaTest::Signs => {
                    if self.signs[k] > 0 {
                        d > 0.0
                    } else {
                        d < 0.0
                    }
                }
                InertiaTest::Count => {
                    let left = if d > 0.0 { &mut positive_left } else { &mut negative_left };
                    if d == 0.0 || *left == 0 {
                        false
                    } else {
                        *left -= 1;
                        true
                    }
                }
            };
            if !passes || !d.is_finite() {
                return false;
            }
            l[l_col_ptr[k]] = d;
        }
        true
    }

    /// Solves with the last factorization, in place (faer's triangular solves: a solve of
    /// our own, written as `factor_numeric` is, took 12% more instructions).
    pub fn solve(&mut self, rhs: &mut [f64]) {
        for (new, &old) in self.perm.iter().enumerate() {
            self.work[new] = rhs[old];
        }
        let ldlt = simplicial::SimplicialLdltRef::new(&self.symbolic, &self.l_values);
        ldlt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut self.work, self.n, 1),
            Par::Seq,
            MemStack::new(&mut self.solve_stack),
        );
        for (new, &old) in self.perm.iter().enumerate() {
            rhs[old] = self.work[new];
        }
    }
}

/// Each row of L's off-diagonal pattern as faer's numeric factorization visits it (its
/// `ereach`: from every entry of the row in the upper triangle `col_ptr`/`row_idx`, the
/// path up the elimination tree `etree` to the first node already seen; the paths found
/// later come first), with the slot in L's values (`l_col_ptr`'s layout: a column's pivot,
/// then its entries in the order of their rows) each entry takes.
fn row_pattern(
    n: usize,
    col_ptr: &[usize],
    row_idx: &[usize],
    etree: &[isize],
    l_col_ptr: &[usize],
) -> (Vec<usize>, Vec<(usize, usize)>) {
    let mut visited = vec![usize::MAX; n];
    let mut next_slot: Vec<usize> = l_col_ptr[..n].to_vec();
    let mut reach_ptr = Vec::with_capacity(n + 1);
    let mut reach = Vec::with_capacity(l_col_ptr[n] - n);
    // Row k's paths, in the order found, and where each starts in `found`.
    let (mut found, mut starts) = (Vec::new(), Vec::new());
    reach_ptr.push(0);
    for k in 0..n {
        visited[k] = k;
        found.clear();
        starts.clear();
        for &start in &row_idx[col_ptr[k]..col_ptr[k + 1]] {
            if start >= k {
                continue;
            }
            starts.push(found.len());
            let mut i = start;
            while visited[i] != k {
                found.push(i);
                visited[i] = k;
                // A node of row k's pattern has a parent (k at the latest); a root ends
                // the path all the same.
                let Ok(parent) = usize::try_from(etree[i]) else { break };
                i = parent;
            }
        }
        // The later path goes in front (faer's stack fills from its top).
        let mut end = found.len();
        for &begin in starts.iter().rev() {
            for &j in &found[begin..end] {
                next_slot[j] += 1;
                reach.push((j, next_slot[j]));
            }
            end = begin;
        }
        reach_ptr.push(reach.len());
    }
    (reach_ptr, reach)
}

/// Upper-triangle CSC (sorted rows, duplicates merged) of `(row, col)` entries, and the
/// position of each entry in it.
fn compress(n: usize, entries: impl Iterator<Item = (usize, usize)>) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let entries: Vec<(usize, usize)> = entries.collect();
    // Ordered by (column, row) with two stable counting sorts, by row and then by column:
    // O(entries + n) instead of a comparison sort's O(entries log entries): a 256 x 7
    // long-path solve, 2,502 M -> 2,439 M instructions (callgrind).
    let by_row = counting_sort(n, (0..entries.len()).collect(), |i| entries[i].0);
    let order = counting_sort(n, by_row, |i| entries[i].1);
    let mut col_ptr = vec![0usize; n + 1];
    let mut row_idx = Vec::with_capacity(entries.len());
    let mut position = vec![0usize; entries.len()];
    let mut last: Option<(usize, usize)> = None;
    for &i in &order {
        let (r, c) = entries[i];
        if last != Some((r, c)) {
            row_idx.push(r);
            col_ptr[c + 1] += 1;
            last = Some((r, c));
        }
        position[i] = row_idx.len() - 1;
    }
    for c in 0..n {
        col_ptr[c + 1] += col_ptr[c];
    }
    (col_ptr, row_idx, position)
}

/// `items` stably ordered by `key` (each below `n`).
fn counting_sort(n: usize, items: Vec<usize>, key: impl Fn(usize) -> usize) -> Vec<usize> {
    let mut start = vec![0usize; n + 1];
    for &i in &items {
        start[key(i) + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut sorted = vec![0usize; items.len()];
    for &i in &items {
        let k = key(i);
        sorted[start[k]] = i;
        start[k] += 1;
    }
    sorted
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_saddle_point_system_and_reports_its_inertia() {
        // [[2, 1, 1], [1, 3, 0], [1, 0, -1]]: inertia (2, 1) with 2 leading positive rows.
        let entries = [(0, 0), (0, 1), (1, 1), (0, 2), (2, 2), (0, 0)];
        let mut factor = KktFactor::new(3, &entries, 2).unwrap();
        assert_eq!(factor.factor(&[1.0, 1.0, 3.0, 1.0, -1.0, 1.0], InertiaTest::Signs), Inertia::Correct);
        let mut x = [1.0, 2.0, 3.0];
        factor.solve(&mut x);
        let a = [[2.0, 1.0, 1.0], [1.0, 3.0, 0.0], [1.0, 0.0, -1.0]];
        for (row, want) in a.iter().zip([1.0, 2.0, 3.0]) {
            let got: f64 = row.iter().zip(&x).map(|(a, x)| a * x).sum();
            assert!((got - want).abs() < 1e-12);
        }
        // The primal block indefinite: the inertia is wrong.
        assert!(matches!(factor.factor(&[-1.0, 1.0, 3.0, 1.0, -1.0, -1.0], InertiaTest::Signs), Inertia::Wrong));
    }

    /// A fixed pseudo-random sequence (an LCG) in `[0, bound)`.
    fn lcg(seed: u64) -> impl FnMut(usize) -> usize {
        let mut state = seed;
        move |bound: usize| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 33) as usize) % bound
        }
    }

    #[test]
    fn the_factor_is_faers_to_the_bit_and_solves_random_saddle_point_systems() {
        for seed in 0..40u64 {
            let mut next = lcg(seed);
            let (n_primal, n_dual) = (5 + next(60), 1 + next(40));
            let n = n_primal + n_dual;
            // A sparse symmetric pattern with a full diagonal, some entries repeated.
            let mut entries: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
            for _ in 0..3 * n {
                let (a, b) = (next(n), next(n));
                entries.push((a.min(b), a.max(b)));
            }
            let mut factor = KktFactor::new(n, &entries, n_primal).unwrap();
            let mut reference = factor.clone();
            for trial in 0..3 {
                // Diagonals large with the expected signs, or (trial 2) a few of them not.
                let values: Vec<f64> = entries
                    .iter()
                    .map(|&(r, c)| {
                        let v = next(2001) as f64 / 1000.0 - 1.0;
                        if r != c {
                            v
                        } else if trial == 2 && next(4) == 0 {
                            -v
                        } else if r < n_primal {
                            3.0 + v
                        } else {
                            -3.0 - v
                        }
                    })
                    .collect();
                let (ours, faers) = (factor.factor(&values, InertiaTest::Signs), reference.factor_with_faer(&values));
                assert_eq!(ours, faers, "seed {seed} trial {trial}");
                if ours != Inertia::Correct {
                    continue;
                }
                let (a, b) = (factor.factor_values(), reference.factor_values());
                assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()), "seed {seed}: L differs");
                let rhs: Vec<f64> = (0..n).map(|_| next(1000) as f64 / 100.0 - 5.0).collect();
                // The factor solves the system (to rounding).
                let mut x = rhs.clone();
                factor.solve(&mut x);
                let mut residual = rhs.clone();
                for (&(r, c), &v) in entries.iter().zip(&values) {
                    residual[r] -= v * x[c];
                    if r != c {
                        residual[c] -= v * x[r];
                    }
                }
                let scale = 1.0 + x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                assert!(residual.iter().all(|r| r.abs() < 1e-8 * scale), "seed {seed}: residual {residual:?}");
            }
        }
    }

    #[test]
    fn the_count_test_is_the_inertia_and_the_signs_test_is_stricter() {
        // Random symmetric matrices with a full diagonal of either sign: `Count` says
        // Correct exactly where the matrix has as many negative eigenvalues as constraint
        // rows (dense eigenvalues, faer's), where no pivot is zero; `Signs` only where
        // `Count` does.
        let (mut count_only, mut both) = (0, 0);
        for seed in 0..200u64 {
            let mut next = lcg(seed);
            let (n_primal, n_dual) = (2 + next(10), 1 + next(6));
            let n = n_primal + n_dual;
            let mut entries: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
            for _ in 0..2 * n {
                let (a, b) = (next(n), next(n));
                entries.push((a.min(b), a.max(b)));
            }
            // Diagonals mostly of their row's sign, off-diagonals in [-2, 2].
            let values: Vec<f64> = entries
                .iter()
                .map(|&(r, c)| {
                    let v = next(2001) as f64 / 500.0 - 2.0;
                    if r != c {
                        v
                    } else {
                        let sign = if (r < n_primal) == (next(5) > 0) { 1.0 } else { -1.0 };
                        sign * (1.0 + v.abs())
                    }
                })
                .collect();
            let mut factor = KktFactor::new(n, &entries, n_primal).unwrap();
            let mut dense = faer::Mat::<f64>::zeros(n, n);
            for (&(r, c), &v) in entries.iter().zip(&values) {
                dense[(r, c)] += v;
                if r != c {
                    dense[(c, r)] += v;
                }
            }
            let eigenvalues = dense.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
            let negative = eigenvalues.iter().filter(|&&v| v < 0.0).count();
            // Away from singular matrices, where rounding decides a pivot's sign.
            if eigenvalues.iter().any(|v| v.abs() < 1e-6) {
                continue;
            }
            let counted = factor.factor(&values, InertiaTest::Count) == Inertia::Correct;
            assert_eq!(counted, negative == n_dual, "seed {seed}: {negative} negative, {n_dual} asked");
            let signed = factor.factor(&values, InertiaTest::Signs) == Inertia::Correct;
            assert!(!signed || counted, "seed {seed}: the signs passed where the inertia is wrong");
            count_only += usize::from(counted && !signed);
            both += usize::from(signed);
        }
        // Both kinds occur among these matrices: the test sees the difference.
        assert!(count_only > 0 && both > 0, "count only {count_only}, both {both}");
    }

    #[test]
    fn each_rows_pattern_lands_on_its_own_row_of_l() {
        let mut next = lcg(7);
        let n = 80;
        let mut entries: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
        for _ in 0..200 {
            let (a, b) = (next(n), next(n));
            entries.push((a.min(b), a.max(b)));
        }
        let factor = KktFactor::new(n, &entries, n).unwrap();
        let rows = factor.symbolic.row_idx();
        for k in 0..n {
            for &(j, slot) in &factor.reach[factor.reach_ptr[k]..factor.reach_ptr[k + 1]] {
                assert!(j < k && rows[slot] == k, "row {k}: column {j}'s slot {slot} holds row {}", rows[slot]);
            }
        }
        assert_eq!(factor.reach.len(), factor.factor_entries() - n);
    }

    #[test]
    fn compress_orders_rows_within_columns_and_maps_every_entry_to_its_place() {
        let n = 40;
        // A fixed pseudo-random sequence (an LCG): entries in no order, with duplicates.
        let mut next = lcg(12345);
        let entries: Vec<(usize, usize)> = (0..600)
            .map(|_| {
                let (a, b) = (next(n), next(n));
                (a.min(b), a.max(b))
            })
            .collect();
        let (col_ptr, row_idx, position) = compress(n, entries.iter().copied());
        let mut distinct = entries.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert_eq!(row_idx.len(), distinct.len());
        for c in 0..n {
            let rows = &row_idx[col_ptr[c]..col_ptr[c + 1]];
            assert!(rows.windows(2).all(|w| w[0] < w[1]), "column {c}: rows {rows:?}");
        }
        for (&(r, c), &p) in entries.iter().zip(&position) {
            assert!(col_ptr[c] <= p && p < col_ptr[c + 1] && row_idx[p] == r, "({r}, {c}) placed at {p}");
        }
    }
}
