//! The normal matrix `Rᵀ W R` of the reduced problem with a fixed sparsity pattern, and its
//! sparse Cholesky factorization with the symbolic analysis done once per contact network.
//!
//! The interior-point method ([`crate::ipm`]) and the exact mode ([`crate::exact`]) factor a
//! matrix `Σ_r w_r R_rᵀR_r` with new weights at every step; the pattern never changes, so the
//! pattern is built once (`O(E log E)`), refilled in `O(E)`, and faer's symbolic analysis (with
//! the fill-reducing ordering of [`crate::ordering`], supernodal or simplicial as faer decides)
//! is reused by every numeric factorization.

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, supernodal, LltRef, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Side};

use crate::ordering::{unknown_permutation, Ordering};
use crate::problem::Problem;

/// The upper triangle of `Σ_r w_r R_rᵀR_r + τ I` with a fixed pattern, assembled once (in the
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
        let mut per_row: Vec<Vec<(usize, f64)>> = vec![Vec::new(); problem.rows.len()];
        for (k, &(c, i, owner, v)) in t.iter().enumerate() {
            if owner == usize::MAX {
                diagonal[c] = position[k];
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

    /// The squares of the diagonal of `L` (the pivots), in the factor's order.
    fn pivots(&self) -> Vec<f64> {
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(symbolic) => {
                // Each column of `L` starts with its diagonal entry.
                let starts = symbolic.col_ptr();
                (0..symbolic.nrows())
                    .map(|j| self.values[starts[j]].powi(2))
                    .collect()
            }
            SymbolicCholeskyRaw::Supernodal(symbolic) => {
                let factor = supernodal::SupernodalLltRef::new(symbolic, &self.values);
                (0..symbolic.n_supernodes())
                    .flat_map(|s| {
                        let block = factor.supernode(s).val();
                        (0..block.ncols()).map(move |j| block[(j, j)].powi(2))
                    })
                    .collect()
            }
        }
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

/// Something that solves `Σ_r w_r R_rᵀR_r x = rhs` for one set of weights: a [`Factor`] of
/// that matrix, or an [`Updated`] factor of a matrix that differs from it in a few rows.
pub trait Solve {
    /// `x` with `Σ_r w_r R_rᵀR_r x = rhs` (up to rounding).
    fn solve(&self, rhs: &[f64]) -> Vec<f64>;
}

impl Solve for Factor {
    fn solve(&self, rhs: &[f64]) -> Vec<f64> {
        Factor::solve(self, rhs)
    }
}

/// The factor of `A = Σ_r w_r R_rᵀR_r` updated for new weights `w_r + c_r` on a few rows `r`
/// without a new factorization (Sherman–Morrison–Woodbury): with `U` the changed rows of `R`
/// as columns and `C = diag(c_r)`, `(A + U C Uᵀ)⁻¹ b = y - W S⁻¹ Uᵀy`, `y = A⁻¹b`,
/// `W = A⁻¹U`, `S = C⁻¹ + UᵀW` (`k × k` for `k` changed rows, factored by LU: rows that leave
/// make `C` negative). Building it costs one pass over the factor with a column for each row
/// not cached yet, a probe and the caller's first right-hand side; each solve after that, one
/// solve with the factor and `O(k n)`. Rows that leave can
/// make the new matrix singular (the rest no longer fix `z`): then `S` is singular or the
/// probe misses, and [`Updated::new`] gives none.
pub struct Updated<'a> {
    problem: &'a Problem,
    base: &'a Factor,
    /// The changed rows.
    rows: Vec<usize>,
    /// `A⁻¹ u_i`, one per changed row.
    w: Vec<Vec<f64>>,
    lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
}

impl<'a> Updated<'a> {
    /// The factor `base` of `Σ_r w_r R_rᵀR_r` (weights `base_weights`) updated to `weights`.
    /// `None` when more than `max_rows` rows changed, or when the updated matrix is singular or
    /// too ill-conditioned for the update (a probe solve misses by more than 1e-8 relative).
    ///
    /// `columns` holds `A⁻¹u_r` of rows solved for before with this `base` (and gains the new
    /// ones): a support that changes again relative to the same base solves only for the rows
    /// not seen yet. With the update comes its solve of `rhs`, done in the same pass over `L`
    /// as the new columns.
    pub fn new(
        problem: &'a Problem,
        base: &'a Factor,
        base_weights: &[f64],
        weights: &[f64],
        max_rows: usize,
        columns: &mut std::collections::HashMap<usize, Vec<f64>>,
        rhs: &[f64],
    ) -> Option<(Self, Vec<f64>)> {
        let mut rows = Vec::new();
        for (r, (a, b)) in base_weights.iter().zip(weights).enumerate() {
            if a != b {
                if rows.len() == max_rows {
                    return None;
                }
                rows.push(r);
            }
        }
        if rows.is_empty() {
            // The matrix factored: no update and no probe (the factor is what a new
            // factorization would give; at N = 10⁵ its own probe misses by 6e-6, traced, which
            // refused it and factored the same matrix again).
            let updated = Updated {
                problem,
                base,
                rows,
                w: Vec::new(),
                lu: nalgebra::DMatrix::<f64>::zeros(0, 0).lu(),
            };
            return Some((updated, base.solve(rhs)));
        }
        let n = problem.unknowns();
        // The cache stays within a few supports' worth of columns.
        if columns.len() + rows.len() > 4 * max_rows {
            columns.clear();
        }
        let missing: Vec<usize> = rows
            .iter()
            .copied()
            .filter(|r| !columns.contains_key(r))
            .collect();
        let units: Vec<Vec<f64>> = missing
            .iter()
            .map(|&r| {
                let mut u = vec![0.0; n];
                problem.rows[r].add_to(1.0, &mut u);
                u
            })
            .collect();
        // The probe, `x = 1` against the new matrix, and `rhs`: their solves with `base` ride
        // in the same pass over `L` as the new columns (a pass with 3 columns costs what 2
        // single solves do, with 12 what 3–4 do: timed with a temporary probe in the warm load
        // steps of the hex 10⁴ box of `granet bench warm`).
        let probe_rhs = problem.normal_mul(weights, &vec![1.0; n]);
        let mut pass: Vec<&[f64]> = units.iter().map(Vec::as_slice).collect();
        pass.push(&probe_rhs);
        pass.push(rhs);
        let mut solved = base.solve_columns(&pass);
        let asked = solved.pop().unwrap_or_default();
        let probe = solved.pop().unwrap_or_default();
        for (r, w) in missing.iter().zip(solved) {
            columns.insert(*r, w);
        }
        let w: Vec<Vec<f64>> = rows.iter().map(|r| columns[r].clone()).collect();
        let k = rows.len();
        let s = nalgebra::DMatrix::from_fn(k, k, |i, j| {
            let diagonal = if i == j {
                1.0 / (weights[rows[i]] - base_weights[rows[i]])
            } else {
                0.0
            };
            diagonal + problem.rows[rows[i]].dot(&w[j])
        });
        let updated = Updated {
            problem,
            base,
            rows,
            w,
            lu: s.lu(),
        };
        let x = updated.correct(probe)?;
        let miss = x.iter().map(|v| (v - 1.0).abs()).fold(0.0, f64::max);
        if miss > 1e-8 {
            return None;
        }
        let solved = updated.correct(asked)?;
        Some((updated, solved))
    }

    fn try_solve(&self, rhs: &[f64]) -> Option<Vec<f64>> {
        self.correct(self.base.solve(rhs))
    }

    /// `(A + U C Uᵀ)⁻¹ b` from `y = A⁻¹ b`: `y - W S⁻¹ Uᵀy`; `None` when `S` is singular.
    fn correct(&self, mut y: Vec<f64>) -> Option<Vec<f64>> {
        if self.rows.is_empty() {
            return Some(y);
        }
        let t = nalgebra::DVector::from_iterator(
            self.rows.len(),
            self.rows.iter().map(|&r| self.problem.rows[r].dot(&y)),
        );
        let v = self.lu.solve(&t)?;
        for (wi, vi) in self.w.iter().zip(v.iter()) {
            for (yk, wk) in y.iter_mut().zip(wi) {
                *yk -= vi * wk;
            }
        }
        Some(y)
    }
}

impl Solve for Updated<'_> {
    fn solve(&self, rhs: &[f64]) -> Vec<f64> {
        // `new` solved with this `S` already: it is not singular.
        self.try_solve(rhs)
            .unwrap_or_else(|| vec![f64::NAN; rhs.len()])
    }
}

/// A factor kept for [`Updated`] solves: its weights, and the columns `A⁻¹u_r` solved for with
/// it so far (by row).
struct Kept {
    factor: Factor,
    weights: Vec<f64>,
    columns: std::collections::HashMap<usize, Vec<f64>>,
    /// The weights of the last update that held ([`Factorizer::updated`]), if any since.
    updated: Option<Vec<f64>>,
}

/// [`Factorizer::numerical_rank`]: a pivot that grows more than this when the shift grows
/// tenfold belongs to a free direction.
const RANK_PIVOT_GROWTH: f64 = 3.0;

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
    /// A factor kept for [`Updated`] solves ([`Factorizer::keep`]).
    kept: Option<Kept>,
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
            kept: None,
            count: 0,
        }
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

    /// Hands a factor that is no longer needed back, so that the next factorization reuses its
    /// memory.
    pub fn recycle(&mut self, factor: Factor) {
        self.spare = Some(factor.values);
    }

    /// Keeps `factor` (of the matrix with `weights`) for [`Updated`] solves of nearby matrices,
    /// in place of the one kept before (whose memory the next factorization reuses).
    pub fn keep(&mut self, factor: Factor, weights: Vec<f64>) {
        let fresh = Kept {
            factor,
            weights,
            columns: Default::default(),
            updated: None,
        };
        if let Some(old) = self.kept.replace(fresh) {
            self.recycle(old.factor);
        }
    }

    /// The kept factor updated to `weights`, and its solve of `rhs` ([`Updated::new`]), if one
    /// is kept and the update holds.
    pub fn updated<'a>(
        &'a mut self,
        problem: &'a Problem,
        weights: &[f64],
        max_rows: usize,
        rhs: &[f64],
    ) -> Option<(Updated<'a>, Vec<f64>)> {
        let Kept {
            factor,
            weights: base_weights,
            columns,
            updated,
        } = self.kept.as_mut()?;
        let held = Updated::new(
            problem,
            factor,
            base_weights,
            weights,
            max_rows,
            columns,
            rhs,
        );
        if held.is_some() {
            *updated = Some(weights.to_vec());
        }
        held
    }

    /// The weights of the last matrix solved with the kept factor: its own, or those of the
    /// last update of it that held. Either matrix is numerically nonsingular (kept factors
    /// need no shift, and an update of a singular matrix does not hold).
    pub fn last_solved_weights(&self) -> Option<&[f64]> {
        let kept = self.kept.as_ref()?;
        Some(kept.updated.as_deref().unwrap_or(&kept.weights))
    }

    /// Frees the numeric memory (a kept or spare factor, the workspace); the symbolic analysis
    /// stays, so the next factorization costs only its numeric part and its allocation.
    pub fn release_numeric(&mut self) {
        self.kept = None;
        self.spare = None;
        self.workspace = None;
    }

    /// Lets the kept factor go (its memory is reused by the next factorization).
    pub fn release_kept(&mut self) {
        if let Some(old) = self.kept.take() {
            self.recycle(old.factor);
        }
    }

    /// The numerical rank of `Σ_r w_r R_rᵀR_r`: its size less the pivots that scale with a
    /// diagonal shift. It is factored twice, shifted by `s` and `10 s` (`s = 1e-15 top`, `top`
    /// the largest diagonal entry; `s` ten times larger while a factorization fails): a
    /// direction the matrix leaves free gives a pivot proportional to the shift (times a growth
    /// that the near-dependent columns before it set, up to 2e5 on the stress case of
    /// `tests/exact.rs`, so no fixed threshold on one factorization tells it from a small true
    /// pivot), a direction it holds one that barely moves. A pivot counts as free when it grew
    /// more than `RANK_PIVOT_GROWTH` (3) times. (faer's dynamic regularization, which replaces
    /// small pivots as they come, fails in 0.24.4 once a dense block passes 64 columns: a
    /// 100 × 100 tridiagonal matrix with one zero row and column gives `NonPositivePivot` at
    /// 64, a throwaway probe.) Two factorizations, counted in [`Factorizer::count`].
    pub fn numerical_rank(&mut self, weights: &[f64]) -> Result<usize, String> {
        if self.matrix.size == 0 {
            return Ok(0);
        }
        self.matrix.fill(weights, 0.0);
        let top = self.matrix.max_diagonal().max(f64::MIN_POSITIVE);
        let mut shift = 1e-15 * top;
        while shift <= 1e-11 * top {
            if let Some(pivots) = self.shifted_pivots(weights, shift) {
                if let Some(wider) = self.shifted_pivots(weights, 10.0 * shift) {
                    let free = pivots
                        .iter()
                        .zip(&wider)
                        .filter(|(p, w)| **w > RANK_PIVOT_GROWTH * **p)
                        .count();
                    return Ok(self.matrix.size - free);
                }
            }
            shift *= 10.0;
        }
        Err("the matrix does not factor even with a diagonal shift".into())
    }

    /// The pivots of the matrix with `weights` shifted by `shift`, if it factors.
    fn shifted_pivots(&mut self, weights: &[f64], shift: f64) -> Option<Vec<f64>> {
        self.matrix.fill(weights, shift);
        let factor = self.factor_current().ok()?;
        let pivots = factor.pivots();
        self.recycle(factor);
        Some(pivots)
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
/// the Newton matrices here are ill-conditioned (penalties against a small curvature), and one
/// refinement round costs two triangular solves, not a factorization.
///
/// Refinement stops once a round fails to halve the residual (it has reached the rounding
/// floor of the factor), keeping the better of the last two iterates. On the crossover's
/// matrices `R_BᵀR_B` the residual stalls after one round or two, and the rounds after that
/// (two triangular solves and a product with `R` and `Rᵀ` each) cost more than the
/// factorization: the warm load steps of `examples/scenes/shear-box-100.toml` in exact mode,
/// `steps = 4`, timed with a temporary probe (0.017 s per factorization, about 0.02 s per
/// five-round refined solve, two of those a crossover round); the `steps` list of
/// `granet run` on that scene shows the warm steps together at 0.17 s against 0.26 s before.
///
/// It also stops at a residual of `1e-14 |rhs|`, and, with [`Refinement::WhileMoving`], once
/// a solve no longer moves the elongations `R x`: the crossover's support solve, whose first
/// correction moved `θ` by 1e-25 to 1e-21 in a warm load step at N = 10⁴ (traced), two
/// solves spent for nothing before the rounding floor stopped it.
pub fn refined_solve<S: Solve + ?Sized>(
    problem: &Problem,
    llt: &S,
    weights: &[f64],
    rhs: &[f64],
    steps: usize,
    enough: Refinement,
) -> Vec<f64> {
    refine(problem, llt, weights, rhs, llt.solve(rhs), steps, enough)
}

/// [`refined_solve`] from `x`, the solve of `rhs` with `llt` done already (with others in one
/// pass over `L`).
pub fn refine<S: Solve + ?Sized>(
    problem: &Problem,
    llt: &S,
    weights: &[f64],
    rhs: &[f64],
    x: Vec<f64>,
    steps: usize,
    enough: Refinement,
) -> Vec<f64> {
    let norm = crate::solve::inf_norm;
    let target = 1e-14 * norm(rhs);
    // `R x` of the iterate before, from `R 0 = 0` (for [`Refinement::WhileMoving`]).
    let mut last_rx = match enough {
        Refinement::WhileMoving(_) => vec![0.0; problem.rows.len()],
        _ => Vec::new(),
    };
    let residual = |x: &[f64]| {
        let rx = problem.r_mul(x);
        let wrx: Vec<f64> = rx.iter().zip(weights).map(|(a, w)| a * w).collect();
        let hx = problem.rt_mul(&wrx);
        let residual: Vec<f64> = rhs.iter().zip(&hx).map(|(b, h)| b - h).collect();
        let mut done = norm(&residual) <= target;
        if let Refinement::WhileMoving(step) = enough {
            let change = rx
                .iter()
                .zip(&last_rx)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            done |= change <= step;
            last_rx = rx;
        }
        (residual, done)
    };
    let correct = |x: &[f64], residual: &[f64]| {
        let c = llt.solve(residual);
        x.iter().zip(&c).map(|(xi, ci)| xi + ci).collect()
    };
    refinement_rounds(x, steps, residual, correct)
}

/// The rounds of iterative refinement, for [`refine`] and the exact mode's multiplier: from
/// `x`, `residual(x)` gives the residual and whether the caller is done with `x`, and
/// `correct(x, residual)` the next iterate, for up to `steps` corrections. Stops once a round
/// fails to halve the residual (`∞`-norm: the rounding floor), keeping the better of the last
/// two iterates.
pub(crate) fn refinement_rounds(
    mut x: Vec<f64>,
    steps: usize,
    mut residual: impl FnMut(&[f64]) -> (Vec<f64>, bool),
    mut correct: impl FnMut(&[f64], &[f64]) -> Vec<f64>,
) -> Vec<f64> {
    // The iterate before `x` and its residual's size.
    let mut previous: Option<(Vec<f64>, f64)> = None;
    for round in 0..=steps {
        let (r, done) = residual(&x);
        if done {
            break;
        }
        let size = crate::solve::inf_norm(&r);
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
        let next = correct(&x, &r);
        previous = Some((std::mem::replace(&mut x, next), size));
    }
    x
}

/// When [`refined_solve`] may stop before the rounding floor.
#[derive(Clone, Copy)]
pub enum Refinement {
    /// At the rounding floor (or a residual of `1e-14 |rhs|`).
    ToFloor,
    /// Also once a round moved `R x` by at most this (`∞`-norm; the first solve moves it from
    /// `0`): a correction, smaller than the move before it, would change the elongations the
    /// caller goes on with by less.
    WhileMoving(f64),
}

/// Solves `H x = rhs`, `H = Σ_r w_r R_rᵀR_r`, by conjugate gradients preconditioned with the
/// factor `llt` of a nearby matrix (the same pattern, a few rows weighted differently: the
/// previous Newton matrix). When `H` differs from the factored matrix in `k` rows, exact
/// arithmetic converges in `k + 1` iterations, each two triangular solves and one product with
/// `R` and `Rᵀ` — far cheaper than a new factorization while `k` is small. Returns `None` when
/// `max_iterations` do not reach `tolerance` (relative to `rhs`).
pub fn preconditioned_cg(
    problem: &Problem,
    llt: &Factor,
    weights: &[f64],
    rhs: &[f64],
    max_iterations: usize,
    tolerance: f64,
) -> Option<Vec<f64>> {
    let norm = crate::solve::inf_norm;
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let apply = |x: &[f64]| problem.normal_mul(weights, x);
    let target = tolerance * norm(rhs);
    let mut x = llt.solve(rhs);
    let hx = apply(&x);
    let mut r: Vec<f64> = rhs.iter().zip(&hx).map(|(b, h)| b - h).collect();
    let mut zr = llt.solve(&r);
    let mut p = zr.clone();
    let mut rz = dot(&r, &zr);
    for _ in 0..=max_iterations {
        if norm(&r) <= target {
            return Some(x);
        }
        let hp = apply(&p);
        let php = dot(&p, &hp);
        if php.is_nan() || php <= 0.0 {
            return None;
        }
        let alpha = rz / php;
        for k in 0..x.len() {
            x[k] += alpha * p[k];
            r[k] -= alpha * hp[k];
        }
        zr = llt.solve(&r);
        let next = dot(&r, &zr);
        let beta = next / rz;
        rz = next;
        for k in 0..p.len() {
            p[k] = zr[k] + beta * p[k];
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ordering::tests::problem as hex_box;

    /// The numerical rank counts the directions a support leaves free: every row (`2n`); no row
    /// at an interior particle (2 free); one row left at a particle (1 free: it may slide
    /// across that contact); two particles cut loose (4). On a small box (whose factor faer
    /// stores column by column) and a larger one (in supernodes), with both orderings.
    #[test]
    fn the_numerical_rank_counts_the_directions_a_support_leaves_free() {
        for side in [6, 100] {
            let p = hex_box(side);
            let n = p.unknowns();
            let rows_at = |k: usize| -> Vec<usize> {
                (0..p.rows.len())
                    .filter(|&r| p.rows[r].from == Some(k) || p.rows[r].to == Some(k))
                    .collect()
            };
            let without = |cut: &[usize], keep: Option<usize>| -> Vec<f64> {
                let mut weights = vec![1.0; p.rows.len()];
                for &k in cut {
                    for r in rows_at(k) {
                        weights[r] = 0.0;
                    }
                }
                if let Some(r) = keep {
                    weights[r] = 1.0;
                }
                weights
            };
            let (a, b) = (0, p.interior - 1);
            let cases = [
                (vec![1.0; p.rows.len()], n),
                (without(&[a], None), n - 2),
                (without(&[a], Some(rows_at(a)[0])), n - 1),
                (without(&[a, b], None), n - 4),
            ];
            for ordering in [Ordering::NestedDissection, Ordering::Amd] {
                let mut factorizer = Factorizer::with_ordering(&p, ordering);
                for (weights, rank) in &cases {
                    let counted = factorizer.numerical_rank(weights).unwrap();
                    assert_eq!(counted, *rank, "side {side}, {ordering:?}");
                }
            }
        }
    }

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
        let size = crate::solve::inf_norm(&solutions[1]);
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

    /// A factor updated in a few rows solves like a new factorization of the changed matrix
    /// (rows that leave, rows that join, a weight that changes); more changed rows than asked
    /// for, or an update that leaves the matrix singular, gives no update.
    #[test]
    fn an_updated_factor_solves_like_a_new_one() {
        let p = hex_box(12);
        let m = p.rows.len();
        let base_weights: Vec<f64> = (0..m).map(|r| if r % 5 == 0 { 0.0 } else { 1.0 }).collect();
        let mut weights = base_weights.clone();
        for r in [1, 2, 3] {
            weights[r] = 0.0; // leave
        }
        for r in [5, 10] {
            weights[r] = 1.0; // join
        }
        weights[7] = 4.0;
        let mut factorizer = Factorizer::new(&p);
        let (base, _) = factorizer.factor(&base_weights).unwrap();
        let (fresh, _) = factorizer.factor(&weights).unwrap();
        let b: Vec<f64> = (0..p.unknowns()).map(|k| (k % 7) as f64 - 3.0).collect();
        let mut columns = std::collections::HashMap::new();
        let (updated, first) =
            Updated::new(&p, &base, &base_weights, &weights, 6, &mut columns, &b)
                .expect("an update");
        let y = fresh.solve(&b);
        // The solve that came with the update and a later one.
        for x in [first, Solve::solve(&updated, &b)] {
            let off = x
                .iter()
                .zip(&y)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(off <= 1e-10 * crate::solve::inf_norm(&y), "{off:.1e}");
        }
        assert!(Updated::new(&p, &base, &base_weights, &weights, 5, &mut columns, &b).is_none());
        // No row changed: the kept factor as it is, even where a probe would miss by far more
        // than 1e-8 (at N = 10⁵ the factors of `R_BᵀR_B` miss by 6e-6; here a factor of the
        // matrix shifted by 0.1 stands in for one that inaccurate).
        let loose = factorizer.factor_shifted(&base_weights, 0.1).unwrap();
        let (same, x) = Updated::new(
            &p,
            &loose,
            &base_weights,
            &base_weights,
            0,
            &mut columns,
            &b,
        )
        .expect("no update");
        assert_eq!(x, loose.solve(&b));
        assert_eq!(Solve::solve(&same, &b), x);
        // Every row of interior particle 0 leaves: its two columns of the matrix vanish.
        let mut singular = base_weights.clone();
        for (r, row) in p.rows.iter().enumerate() {
            if row.to == Some(0) || row.from == Some(0) {
                singular[r] = 0.0;
            }
        }
        assert!(Updated::new(&p, &base, &base_weights, &singular, 16, &mut columns, &b).is_none());
    }

    /// A [`Solve`] that counts its solves.
    struct Counting<'a>(&'a Factor, std::cell::Cell<usize>);

    impl Solve for Counting<'_> {
        fn solve(&self, rhs: &[f64]) -> Vec<f64> {
            self.1.set(self.1.get() + 1);
            self.0.solve(rhs)
        }
    }

    /// Refinement stops once a solve moves `R x` by at most the bound of `WhileMoving`; with
    /// a bound of 0 it runs as `ToFloor`. The answer stays within that bound of the refined
    /// one in `R x`.
    #[test]
    fn refinement_stops_once_the_elongations_stop_moving() {
        let p = hex_box(30);
        // A shifted factor: its solves miss, so refinement has rounds to run.
        let weights: Vec<f64> = (0..p.rows.len()).map(|r| 1.0 + (r % 3) as f64).collect();
        let llt = Factorizer::new(&p).factor_shifted(&weights, 1e-3).unwrap();
        let b: Vec<f64> = (0..p.unknowns()).map(|k| (k % 7) as f64 - 3.0).collect();
        let run = |enough: Refinement| {
            let counting = Counting(&llt, Default::default());
            let x = refined_solve(&p, &counting, &weights, &b, 10, enough);
            (x, counting.1.get())
        };
        let (floor, floor_solves) = run(Refinement::ToFloor);
        assert!(floor_solves >= 3, "{floor_solves} solves");
        assert_eq!(run(Refinement::WhileMoving(0.0)).1, floor_solves);
        assert_eq!(run(Refinement::WhileMoving(f64::INFINITY)).1, 1);
        let (x, solves) = run(Refinement::WhileMoving(1e-6));
        assert!(
            1 < solves && solves < floor_solves,
            "{solves} against {floor_solves}"
        );
        let (rx, rfloor) = (p.r_mul(&x), p.r_mul(&floor));
        let off = rx
            .iter()
            .zip(&rfloor)
            .fold(0.0f64, |m, (a, c)| m.max((a - c).abs()));
        assert!(off <= 1e-6, "{off:.1e}");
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
                / crate::solve::inf_norm(&b)
        };
        let mut factorizer = Factorizer::new(&p);
        for shift in [1e-14, 1e-8, 1e-4, 1e-1] {
            let llt = factorizer.factor_shifted(&weights, shift).unwrap();
            let first = residual(&llt.solve(&b));
            let refined = residual(&refined_solve(
                &p,
                &llt,
                &weights,
                &b,
                10,
                Refinement::ToFloor,
            ));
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
