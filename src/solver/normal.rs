//! The normal matrix `Rᵀ W R` of the reduced problem with a fixed sparsity pattern, and its
//! sparse Cholesky factorization with the symbolic analysis done once per contact network.
//!
//! The interior point ([`super::ipm`]) and the certificate's projection ([`super::certify`]) factor a
//! matrix `Σ_r w_r R_rᵀR_r` with new weights at every step; the pattern never changes, so the
//! pattern is built once (`O(E log E)`), refilled in `O(E)`, and faer's symbolic analysis (with
//! the fill-reducing ordering of [`crate::solver::ordering`], supernodal or simplicial as faer decides)
//! is reused by every numeric factorization.

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Side};

use crate::model::problem::Problem;
use crate::solver::ordering::{unknown_permutation, Ordering};

/// The upper triangle of `Σ_r w_r R_rᵀR_r + τ I` (plus the free directions' pins) with a fixed pattern, assembled once (in the
/// fill-reducing order, so that faer factors it without permuting it at every factorization)
/// and refilled in `O(E)` for new weights.
pub struct NormalMatrix {
    size: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Per row of `R`, its contributions `(position, coefficient)`; row `r` owns
    /// `entries[offsets[r]..offsets[r + 1]]`.
    entries: Vec<(usize, f64)>,
    offsets: Vec<usize>,
    diagonal: Vec<usize>,
    /// The free directions' `e eᵀ` on their particles' blocks, `(position, coefficient)`:
    /// added at the scale of the largest diagonal entry, so that the matrix is definite along
    /// them and the solves, whose right-hand sides are orthogonal to them, do not drift there.
    pins: Vec<(usize, f64)>,
    /// Whether [`NormalMatrix::fill`] adds the pins (the solver's factorizations; the rank
    /// checks look for the null vectors the pins would hide).
    pinned: bool,
    values: Vec<f64>,
}

impl NormalMatrix {
    /// The pattern of `RᵀR` (with its whole diagonal) for `problem`, with the unknowns
    /// renumbered by `inverse` when given (unknown `u` becomes `inverse[u]`), so that a
    /// factorization in that order needs no permutation of its own.
    ///
    /// # Runtime
    /// `O(E log E)`.
    pub fn new(problem: &Problem, inverse: Option<&[usize]>) -> Self {
        let size = problem.unknowns();
        let map = |u: usize| inverse.map_or(u, |p| p[u]);
        // (column, row, owner row of R, coefficient); the diagonal with owner usize::MAX.
        let mut t: Vec<(usize, usize, usize, f64)> =
            Vec::with_capacity(10 * problem.rows.len() + size);
        for (r, row) in problem.rows.iter().enumerate() {
            for (i, j, v) in row.normal_entries() {
                let (i, j) = (map(i), map(j));
                if i <= j {
                    t.push((j, i, r, v));
                }
            }
        }
        for k in 0..size {
            t.push((k, k, usize::MAX, 0.0));
        }
        // The free directions' blocks, owner `usize::MAX - 1 - f` for free direction `f`.
        let free = problem.free_directions();
        for (f, d) in free.iter().enumerate() {
            let e = [d.direction.x, d.direction.y];
            for a in 0..2 {
                for b in 0..2 {
                    let (i, j) = (map(2 * d.unknown + a), map(2 * d.unknown + b));
                    if i <= j {
                        t.push((j, i, usize::MAX - 1 - f, e[a] * e[b]));
                    }
                }
            }
        }
        t.sort_unstable_by_key(|&(c, i, _, _)| (c, i));
        let mut col_ptr = vec![0usize; size + 1];
        let mut row_idx = Vec::new();
        let mut position = Vec::with_capacity(t.len());
        for (k, &(c, i, _, _)) in t.iter().enumerate() {
            if k == 0 || (c, i) != (t[k - 1].0, t[k - 1].1) {
                row_idx.push(i);
                col_ptr[c + 1] += 1;
            }
            position.push(row_idx.len() - 1);
        }
        for c in 0..size {
            col_ptr[c + 1] += col_ptr[c];
        }
        let mut diagonal = vec![0usize; size];
        let mut pins = Vec::new();
        let mut per_row: Vec<Vec<(usize, f64)>> = vec![Vec::new(); problem.rows.len()];
        for (k, &(c, i, owner, v)) in t.iter().enumerate() {
            if owner == usize::MAX {
                diagonal[c] = position[k];
            } else if owner >= usize::MAX - free.len() {
                pins.push((position[k], v));
            } else {
                debug_assert!(i <= c);
                per_row[owner].push((position[k], v));
            }
        }
        let mut offsets = Vec::with_capacity(problem.rows.len() + 1);
        let mut entries = Vec::with_capacity(10 * problem.rows.len());
        offsets.push(0);
        for list in per_row {
            entries.extend(list);
            offsets.push(entries.len());
        }
        let values = vec![0.0; row_idx.len()];
        NormalMatrix {
            size,
            col_ptr,
            row_idx,
            entries,
            offsets,
            diagonal,
            pins,
            pinned: false,
            values,
        }
    }

    /// Refills the values with weights `w` per row and the shift `τ` on the diagonal.
    pub fn fill(&mut self, weights: &[f64], shift: f64) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
        for (r, &w) in weights.iter().enumerate() {
            if w == 0.0 {
                continue;
            }
            for &(p, c) in &self.entries[self.offsets[r]..self.offsets[r + 1]] {
                self.values[p] += w * c;
            }
        }
        if self.pinned && !self.pins.is_empty() {
            let top = self.max_diagonal().max(f64::MIN_POSITIVE);
            for &(p, c) in &self.pins {
                self.values[p] += top * c;
            }
        }
        if shift != 0.0 {
            for &p in &self.diagonal {
                self.values[p] += shift;
            }
        }
    }

    /// The symbolic structure.
    pub fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        SymbolicSparseColMatRef::new_checked(
            self.size,
            self.size,
            &self.col_ptr,
            None,
            &self.row_idx,
        )
    }

    /// The current matrix.
    pub fn matrix(&self) -> SparseColMatRef<'_, usize, f64> {
        SparseColMatRef::new(self.symbolic(), &self.values)
    }

    /// The largest diagonal entry of the current values.
    pub fn max_diagonal(&self) -> f64 {
        self.diagonal
            .iter()
            .fold(0.0f64, |m, &p| m.max(self.values[p].abs()))
    }
}

/// The parallelism of the factorizations and solves: sequential, unless the environment
/// variable `GRANET_THREADS` asks for more threads. On the 2-core machine this was measured on
/// (`granet bench ordering`, one process per setting), faer's rayon parallelism made every
/// factorization slower: at N = 10⁶ (hex, nested dissection) 16.4 s against 8.6 s sequential,
/// at N = 10⁵ 0.48 s against 0.37 s, and the whole `granet run` at N = 10⁴ 2.3 s against 1.5 s
/// (the threads spend their time in `sched_yield` on the small supernodes). Compare with
/// `GRANET_THREADS=2 granet bench ordering` against `granet bench ordering`.
pub fn parallelism() -> faer::Par {
    static PAR: std::sync::OnceLock<faer::Par> = std::sync::OnceLock::new();
    *PAR.get_or_init(|| {
        match std::env::var("GRANET_THREADS")
            .ok()
            .and_then(|v| v.trim().parse::<usize>().ok())
        {
            Some(n) if n > 1 => faer::Par::rayon(n),
            _ => faer::Par::Seq,
        }
    })
}

/// A numeric Cholesky factor `P A Pᵀ = L Lᵀ` of the normal matrix.
#[derive(Clone)]
pub struct Factor {
    symbolic: Arc<SymbolicCholesky<usize>>,
    /// `P` when the matrix was assembled in the permuted order (`forward[k]` is the unknown
    /// numbered `k`); `None` when faer permutes itself (AMD).
    forward: Option<Arc<Vec<usize>>>,
    values: Vec<f64>,
}

impl Factor {
    /// Solves `A x = rhs`.
    pub fn solve(&self, rhs: &[f64]) -> Vec<f64> {
        self.solve_columns(&[rhs]).pop().unwrap_or_default()
    }

    /// Stored entries of `L` (its fill).
    pub fn factor_entries(&self) -> usize {
        self.values.len()
    }

    /// Solves `A X = B` for the columns of `B` in one pass over `L` (one column: [`Factor::solve`]).
    pub fn solve_columns(&self, columns: &[&[f64]]) -> Vec<Vec<f64>> {
        let k = columns.len();
        let n = columns.first().map_or(0, |c| c.len());
        if n == 0 {
            return columns.iter().map(|c| c.to_vec()).collect();
        }
        let mut x = Vec::with_capacity(n * k);
        for c in columns {
            match &self.forward {
                Some(forward) => x.extend(forward.iter().map(|&u| c[u])),
                None => x.extend_from_slice(c),
            }
        }
        let par = parallelism();
        let mut buffer = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(k, par));
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut x, n, k),
            par,
            MemStack::new(&mut buffer),
        );
        match &self.forward {
            Some(forward) => x
                .chunks(n)
                .map(|column| {
                    let mut out = vec![0.0; n];
                    for (j, &u) in forward.iter().enumerate() {
                        out[u] = column[j];
                    }
                    out
                })
                .collect(),
            None if k == 1 => vec![x],
            None => x.chunks(n).map(<[f64]>::to_vec).collect(),
        }
    }
}

/// Numeric Cholesky factorizations sharing one symbolic analysis.
pub struct Factorizer {
    matrix: NormalMatrix,
    ordering: Ordering,
    /// The nested-dissection order the matrix is assembled in (`None` for AMD).
    forward: Option<Arc<Vec<usize>>>,
    symbolic: Option<Arc<SymbolicCholesky<usize>>>,
    /// The values of a factor handed back with [`Factorizer::recycle`], and the numeric
    /// workspace: reused, because allocating `L` afresh made every factorization fault in its
    /// pages (15 % of a whole N = 10⁵ run in page faults and zeroing, `perf`).
    spare: Option<Vec<f64>>,
    workspace: Option<MemBuffer>,
    /// Numeric factorizations done.
    pub count: usize,
}

impl Factorizer {
    /// The pattern of `problem` with the default ordering (nested dissection); the symbolic
    /// analysis happens at the first factorization.
    pub fn new(problem: &Problem) -> Self {
        Self::with_ordering(problem, Ordering::default())
    }

    /// The pattern of `problem` with the fill-reducing `ordering`.
    pub fn with_ordering(problem: &Problem, ordering: Ordering) -> Self {
        let permutation = unknown_permutation(problem, ordering);
        let matrix = NormalMatrix::new(problem, permutation.as_ref().map(|(_, inv)| &inv[..]));
        Factorizer {
            matrix,
            ordering,
            forward: permutation.map(|(forward, _)| Arc::new(forward)),
            symbolic: None,
            spare: None,
            workspace: None,
            count: 0,
        }
    }

    /// Takes the values of `problem`, the same contacts at a new geometry (an updated load
    /// step): the symbolic analysis is kept when the pattern is unchanged, and redone on first
    /// use otherwise. Returns whether it was kept.
    pub fn refresh(&mut self, problem: &Problem) -> bool {
        let inverse = self.forward.as_ref().map(|forward| {
            let mut inverse = vec![0; forward.len()];
            for (k, &u) in forward.iter().enumerate() {
                inverse[u] = k;
            }
            inverse
        });
        let mut matrix = NormalMatrix::new(problem, inverse.as_deref());
        let same = inverse
            .as_ref()
            .is_none_or(|i| i.len() == problem.unknowns())
            && matrix.col_ptr == self.matrix.col_ptr
            && matrix.row_idx == self.matrix.row_idx;
        if same {
            matrix.pinned = self.matrix.pinned;
            self.matrix = matrix;
        } else {
            let count = self.count;
            *self = Factorizer::with_ordering(problem, self.ordering);
            self.count = count;
        }
        same
    }

    /// The symbolic analysis (done on first use).
    fn symbolic(&mut self) -> Result<Arc<SymbolicCholesky<usize>>, String> {
        if self.symbolic.is_none() {
            // Nested dissection: the matrix is already in that order.
            let ordering = match self.ordering {
                Ordering::Amd => SymmetricOrdering::Amd,
                Ordering::NestedDissection => SymmetricOrdering::Identity,
            };
            let s = factorize_symbolic_cholesky(
                self.matrix.symbolic(),
                Side::Upper,
                ordering,
                Default::default(),
            )
            .map_err(|e| format!("symbolic Cholesky failed: {e:?}"))?;
            self.symbolic = Some(Arc::new(s));
        }
        Ok(self.symbolic.clone().expect("set above"))
    }

    /// Factors `Σ_r w_r R_rᵀR_r`. When that is not numerically positive definite (rank
    /// `R < 2n`, or rounding in nearly singular directions) a diagonal shift, growing from
    /// `1e-13` of the largest diagonal entry, is added and reported.
    pub fn factor(&mut self, weights: &[f64]) -> Result<(Factor, f64), String> {
        if self.matrix.size == 0 {
            return Err("nothing to factor".into());
        }
        self.matrix.fill(weights, 0.0);
        let top = self.matrix.max_diagonal().max(f64::MIN_POSITIVE);
        let mut shift = 0.0;
        for attempt in 0..8 {
            if attempt > 0 {
                shift = top * 1e-13 * 100f64.powi(attempt - 1);
                self.matrix.fill(weights, shift);
            }
            if let Ok(factor) = self.factor_current() {
                return Ok((factor, shift));
            }
        }
        Err("the Newton matrix is not positive definite even with a diagonal shift".into())
    }

    /// Factors `Σ_r w_r R_rᵀR_r + shift I` once, without retrying.
    pub fn factor_shifted(&mut self, weights: &[f64], shift: f64) -> Result<Factor, String> {
        if self.matrix.size == 0 {
            return Err("nothing to factor".into());
        }
        self.matrix.fill(weights, shift);
        self.factor_current()
            .map_err(|_| "the matrix is not numerically positive definite".to_string())
    }

    /// Makes every later factorization definite along the free directions of single particles
    /// ([`crate::unstable::problem::FreeDirection`]) by adding their `e eᵀ` at the scale of
    /// the largest diagonal entry: the solver's right-hand sides are orthogonal to them, so
    /// the solutions do not change, and nothing drifts along them.
    pub fn pin_free_directions(&mut self) {
        self.matrix.pinned = true;
    }

    /// Hands a factor that is no longer needed back, so that the next factorization reuses its
    /// memory.
    pub fn recycle(&mut self, factor: Factor) {
        self.spare = Some(factor.values);
    }

    /// Frees the numeric memory (the spare factor, the workspace); the symbolic analysis stays,
    /// so the next factorization costs only its numeric part and its allocation.
    pub fn release_numeric(&mut self) {
        self.spare = None;
        self.workspace = None;
    }

    fn factor_current(&mut self) -> Result<Factor, String> {
        let symbolic = self.symbolic()?;
        self.count += 1;
        let par = parallelism();
        let len = symbolic.len_val();
        // faer zeroes the values itself; a fresh buffer only needs the right length.
        let mut values = match self.spare.take() {
            Some(v) if v.len() == len => v,
            _ => vec![0.0; len],
        };
        if self.workspace.is_none() {
            self.workspace = Some(
                MemBuffer::try_new(
                    symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
                )
                .map_err(|_| "out of memory for the Cholesky workspace".to_string())?,
            );
        }
        let workspace = self.workspace.as_mut().expect("set above");
        let outcome = symbolic
            .factorize_numeric_llt(
                &mut values,
                self.matrix.matrix(),
                Side::Upper,
                LltRegularization::default(),
                par,
                MemStack::new(workspace),
                Default::default(),
            )
            .map(|_| ())
            .map_err(|e| format!("{e:?}"));
        match outcome {
            Ok(()) => Ok(Factor {
                symbolic,
                forward: self.forward.clone(),
                values,
            }),
            Err(e) => {
                self.spare = Some(values);
                Err(e)
            }
        }
    }
}

/// Solves `Σ_r w_r R_rᵀR_r x = rhs` with the factor `llt` of that matrix (or of a slightly
/// shifted one) and up to `steps` rounds of iterative refinement against the unshifted matrix:
/// these matrices are ill-conditioned (penalties against a small curvature), and a round costs
/// two triangular solves and a product with `R` and `Rᵀ`, not a factorization. Refinement stops
/// at a residual of `1e-14 |rhs|` or once a round fails to halve the residual (the rounding floor
/// of the factor), keeping the better of the last two iterates.
pub fn refined_solve(
    problem: &Problem,
    llt: &Factor,
    weights: &[f64],
    rhs: &[f64],
    steps: usize,
) -> Vec<f64> {
    let norm = crate::solver::types::inf_norm;
    let target = 1e-14 * norm(rhs);
    let residual = |x: &[f64]| -> Vec<f64> {
        let hx = problem.normal_mul(weights, x);
        rhs.iter().zip(&hx).map(|(b, h)| b - h).collect()
    };
    let mut x = llt.solve(rhs);
    // The iterate before `x` and its residual's size.
    let mut previous: Option<(Vec<f64>, f64)> = None;
    for round in 0..=steps {
        let r = residual(&x);
        let size = norm(&r);
        if size <= target {
            break;
        }
        if let Some((before, last)) = previous.take() {
            if size > 0.5 * last {
                if size > last {
                    x = before;
                }
                break;
            }
        }
        if round == steps {
            break;
        }
        let c = llt.solve(&r);
        let next = x.iter().zip(&c).map(|(xi, ci)| xi + ci).collect();
        previous = Some((std::mem::replace(&mut x, next), size));
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::ordering::tests::problem as hex_box;

    /// Both orderings solve `RᵀR x = b` to rounding, and nested dissection stores no more of
    /// `L` than AMD (measured at N = 10⁴: 1.53 against 1.60 million entries; at N = 10⁶, 283
    /// against 403 million, `granet bench ordering`).
    #[test]
    fn nested_dissection_solves_alike_with_less_fill_than_amd() {
        let p = hex_box(100);
        let weights = vec![1.0; p.rows.len()];
        let b: Vec<f64> = (0..p.unknowns()).map(|k| (k % 7) as f64 - 3.0).collect();
        let mut solutions = Vec::new();
        let mut fill = Vec::new();
        for ordering in [Ordering::NestedDissection, Ordering::Amd] {
            let factor = Factorizer::with_ordering(&p, ordering)
                .factor_shifted(&weights, 0.0)
                .unwrap();
            let x = factor.solve(&b);
            let hx = p.rt_mul(&p.r_mul(&x));
            let residual = hx
                .iter()
                .zip(&b)
                .fold(0.0f64, |m, (h, v)| m.max((h - v).abs()));
            assert!(residual <= 1e-10, "{ordering:?}: residual {residual:.1e}");
            solutions.push(x);
            fill.push(factor.factor_entries());
        }
        let difference = solutions[0]
            .iter()
            .zip(&solutions[1])
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let size = crate::solver::types::inf_norm(&solutions[1]);
        assert!(
            difference <= 1e-8 * size,
            "the orderings disagree by {difference:.1e}"
        );
        assert!(
            fill[0] <= fill[1],
            "nested dissection {} against AMD {}",
            fill[0],
            fill[1]
        );
    }

    /// Iterative refinement with the factor of a shifted matrix never returns an iterate worse
    /// than the first solve, and reaches the rounding floor when the shift is small.
    #[test]
    fn refinement_never_makes_the_residual_worse() {
        let p = hex_box(30);
        // Weights spanning decades, as in the interior point's Newton matrices.
        let weights: Vec<f64> = (0..p.rows.len())
            .map(|r| 10f64.powi((r % 9) as i32 - 4))
            .collect();
        let b: Vec<f64> = (0..p.unknowns()).map(|k| (k % 7) as f64 - 3.0).collect();
        let residual = |x: &[f64]| {
            p.normal_mul(&weights, x)
                .iter()
                .zip(&b)
                .fold(0.0f64, |m, (h, v)| m.max((h - v).abs()))
                / crate::solver::types::inf_norm(&b)
        };
        let mut factorizer = Factorizer::new(&p);
        for shift in [1e-14, 1e-8, 1e-4, 1e-1] {
            let llt = factorizer.factor_shifted(&weights, shift).unwrap();
            let first = residual(&llt.solve(&b));
            let refined = residual(&refined_solve(&p, &llt, &weights, &b, 10));
            assert!(
                refined <= first,
                "shift {shift:e}: {refined:.1e} against {first:.1e}"
            );
            // The rounding floor of these weights is about 5e-11 (measured: a shift of 1e-4
            // starts at 3.7e-3 and ends at 4.8e-11; one of 0.1 stalls near 0.35, no worse).
            if shift <= 1e-4 {
                assert!(refined <= 1e-9, "shift {shift:e}: {refined:.1e}");
            }
            factorizer.recycle(llt);
        }
    }
}
