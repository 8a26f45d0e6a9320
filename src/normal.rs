//! The normal matrix `Rᵀ W R` of the reduced problem with a fixed sparsity pattern, and its
//! sparse Cholesky factorization with the symbolic analysis done once per contact network.
//!
//! The interior-point method ([`crate::ipm`]) and the exact mode ([`crate::exact`]) factor a
//! matrix `Σ_r w_r R_rᵀR_r` with new weights at every step; the pattern never changes, so the
//! pattern is built once (`O(E log E)`), refilled in `O(E)`, and faer's symbolic analysis (AMD
//! ordering, supernodal or simplicial as faer decides) is reused by every numeric factorization.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::Side;

use crate::problem::Problem;

/// The lower triangle of `Σ_r w_r R_rᵀR_r + τ I` with a fixed pattern: assembled once, refilled
/// in `O(E)` for new weights.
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
    /// The pattern of `RᵀR` (with its whole diagonal) for `problem`.
    ///
    /// # Runtime
    /// `O(E log E)`.
    pub fn new(problem: &Problem) -> Self {
        let size = problem.unknowns();
        // (column, row, owner row of R, coefficient); the diagonal with owner usize::MAX.
        let mut t: Vec<(usize, usize, usize, f64)> =
            Vec::with_capacity(10 * problem.rows.len() + size);
        for (r, row) in problem.rows.iter().enumerate() {
            for (i, j, v) in row.normal_entries() {
                if i >= j {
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
                debug_assert!(i >= c);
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

/// Numeric Cholesky factorizations sharing one symbolic analysis.
pub struct Factorizer {
    matrix: NormalMatrix,
    symbolic: Option<SymbolicLlt<usize>>,
    /// Numeric factorizations done.
    pub count: usize,
}

impl Factorizer {
    /// The pattern of `problem`; the symbolic analysis happens at the first factorization.
    pub fn new(problem: &Problem) -> Self {
        Factorizer {
            matrix: NormalMatrix::new(problem),
            symbolic: None,
            count: 0,
        }
    }

    /// Factors `Σ_r w_r R_rᵀR_r`. When that is not numerically positive definite (rank
    /// `R < 2n`, or rounding in nearly singular directions) a diagonal shift, growing from
    /// `1e-13` of the largest diagonal entry, is added and reported.
    pub fn factor(&mut self, weights: &[f64]) -> Result<(Llt<usize, f64>, f64), String> {
        if self.matrix.size == 0 {
            return Err("nothing to factor".into());
        }
        if self.symbolic.is_none() {
            let s = SymbolicLlt::try_new(self.matrix.symbolic(), Side::Lower)
                .map_err(|e| format!("symbolic Cholesky failed: {e:?}"))?;
            self.symbolic = Some(s);
        }
        let symbolic = self.symbolic.clone().expect("set above");
        self.matrix.fill(weights, 0.0);
        let top = self.matrix.max_diagonal().max(f64::MIN_POSITIVE);
        let mut shift = 0.0;
        for attempt in 0..8 {
            if attempt > 0 {
                shift = top * 1e-13 * 100f64.powi(attempt - 1);
                self.matrix.fill(weights, shift);
            }
            self.count += 1;
            if let Ok(llt) =
                Llt::try_new_with_symbolic(symbolic.clone(), self.matrix.matrix(), Side::Lower)
            {
                return Ok((llt, shift));
            }
        }
        Err("the Newton matrix is not positive definite even with a diagonal shift".into())
    }
}

/// Solves `L Lᵀ x = rhs`.
pub fn solve_with(llt: &Llt<usize, f64>, rhs: &[f64]) -> Vec<f64> {
    let b = faer::Col::<f64>::from_fn(rhs.len(), |i| rhs[i]);
    let x = llt.solve(&b);
    (0..rhs.len()).map(|i| x[i]).collect()
}

/// Solves `Σ_r w_r R_rᵀR_r x = rhs` with the factor `llt` of that matrix (or of a slightly
/// shifted one) and up to `steps` rounds of iterative refinement against the unshifted matrix:
/// the Newton matrices here are ill-conditioned (penalties against a small curvature), and one
/// refinement round costs two triangular solves, not a factorization.
pub fn refined_solve(
    problem: &Problem,
    llt: &Llt<usize, f64>,
    weights: &[f64],
    rhs: &[f64],
    steps: usize,
) -> Vec<f64> {
    let norm = crate::solve::inf_norm;
    let mut x = solve_with(llt, rhs);
    let target = 1e-14 * norm(rhs);
    for _ in 0..steps {
        let rx = problem.r_mul(&x);
        let wrx: Vec<f64> = rx.iter().zip(weights).map(|(a, w)| a * w).collect();
        let hx = problem.rt_mul(&wrx);
        let residual: Vec<f64> = rhs.iter().zip(&hx).map(|(b, h)| b - h).collect();
        if norm(&residual) <= target {
            break;
        }
        let c = solve_with(llt, &residual);
        for (xi, ci) in x.iter_mut().zip(&c) {
            *xi += ci;
        }
    }
    x
}

/// Solves `H x = rhs`, `H = Σ_r w_r R_rᵀR_r`, by conjugate gradients preconditioned with the
/// factor `llt` of a nearby matrix (the same pattern, a few rows weighted differently: the
/// previous Newton matrix). When `H` differs from the factored matrix in `k` rows, exact
/// arithmetic converges in `k + 1` iterations, each two triangular solves and one product with
/// `R` and `Rᵀ` — far cheaper than a new factorization while `k` is small. Returns `None` when
/// `max_iterations` do not reach `tolerance` (relative to `rhs`).
pub fn preconditioned_cg(
    problem: &Problem,
    llt: &Llt<usize, f64>,
    weights: &[f64],
    rhs: &[f64],
    max_iterations: usize,
    tolerance: f64,
) -> Option<Vec<f64>> {
    let norm = crate::solve::inf_norm;
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let apply = |x: &[f64]| {
        let rx = problem.r_mul(x);
        let wrx: Vec<f64> = rx.iter().zip(weights).map(|(a, w)| a * w).collect();
        problem.rt_mul(&wrx)
    };
    let target = tolerance * norm(rhs);
    let mut x = solve_with(llt, rhs);
    let hx = apply(&x);
    let mut r: Vec<f64> = rhs.iter().zip(&hx).map(|(b, h)| b - h).collect();
    let mut zr = solve_with(llt, &r);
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
        zr = solve_with(llt, &r);
        let next = dot(&r, &zr);
        let beta = next / rz;
        rz = next;
        for k in 0..p.len() {
            p[k] = zr[k] + beta * p[k];
        }
    }
    None
}
