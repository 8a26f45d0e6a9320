//! The reduced problem of paper §2.3, assembled and nondimensionalized.
//!
//! Unknowns `z` are the interior displacements, `θ = R z + a` the elongations. In physical units
//! the problem is `min 1/2 d⁻³ |θ - d δ|²` subject to `θ >= 0`. Dividing by `d⁻²` and measuring
//! lengths in the wall-motion scale `s` (docs/model.md, "Scaling") gives the form that is solved:
//!
//! ```text
//! min  1/2 κ |θ̃|² - δ̃ · θ̃     s.t.  θ̃ = R z̃ + ã >= 0,     θ = s θ̃,  z = s z̃,  a = s ã,
//! ```
//!
//! with `κ = s / d`, `δ̃ = δ` (with pre-stress, when `s <= d`) or `κ = 1`, `δ̃ = 0` (without).
//! When the walls move more than `d` (`s > d`) the objective is divided by `s / d` once more:
//! `κ = 1`, `δ̃ = δ d / s` (seen: at `d = 1e-30` the undivided form, `κ = 7e28`, was declared
//! primal infeasible, and `d = 1e-8` took 218 iterations). Every coefficient is then at most 1
//! for any `d` and any unit of length, and the minimizer is the same. Only rows with an
//! interior end enter; rows joining two boundary particles are constants (`θ_e = a_e`).

use nalgebra::Vector2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::model::boundary::Boundary;
use crate::model::graph::ContactGraph;
use crate::model::packing::Packing;
use crate::model::scene::{Delta, Effects, ModelSpec};

/// A sparse matrix in compressed sparse column form, rows sorted within each column.
pub type Csc = clarabel::algebra::CscMatrix<f64>;

/// Resolves `[model].delta` to one value per edge in canonical order.
pub fn resolve_delta(delta: &Delta, edges: usize) -> Result<Vec<f64>> {
    match delta {
        Delta::Constant(v) => Ok(vec![*v; edges]),
        Delta::List(list) => {
            if list.len() != edges {
                return Err(Error::field(
                    "model.delta",
                    format!(
                        "the list has {} values but the contact graph has {edges} edges",
                        list.len()
                    ),
                ));
            }
            Ok(list.clone())
        }
        Delta::Uniform {
            uniform: [lo, hi],
            seed,
        } => {
            let mut rng = ChaCha8Rng::seed_from_u64(*seed);
            Ok((0..edges)
                .map(|_| lo + (hi - lo) * rng.random::<f64>())
                .collect())
        }
    }
}

/// One row of `R`: an edge with at least one interior end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// The edge id.
    pub edge: usize,
    /// Interior index of the `i` end (`None`: boundary).
    pub from: Option<usize>,
    /// Interior index of the `j` end.
    pub to: Option<usize>,
    /// `q_e`.
    pub q: Vector2<f64>,
}

impl Row {
    /// `R_r z`: this row of `R` applied to `z`. With two interior ends it is formed as
    /// `q · (z_j - z_i)`, so that its rounding is relative to the relative displacement rather
    /// than to `|z|` (where a cluster moves with a wall, `|z_j - z_i|` is far below `|z|`).
    pub fn dot(&self, z: &[f64]) -> f64 {
        let at = |k: usize| (z[2 * k], z[2 * k + 1]);
        match (self.to, self.from) {
            (Some(j), Some(i)) => {
                let ((xj, yj), (xi, yi)) = (at(j), at(i));
                self.q.x * (xj - xi) + self.q.y * (yj - yi)
            }
            (Some(j), None) => {
                let (x, y) = at(j);
                self.q.x * x + self.q.y * y
            }
            (None, Some(i)) => {
                let (x, y) = at(i);
                -(self.q.x * x + self.q.y * y)
            }
            (None, None) => 0.0,
        }
    }

    /// `out += v R_rᵀ`: this row of `R`, times `v`, added to `out`.
    pub fn add_to(&self, v: f64, out: &mut [f64]) {
        if let Some(k) = self.to {
            out[2 * k] += self.q.x * v;
            out[2 * k + 1] += self.q.y * v;
        }
        if let Some(k) = self.from {
            out[2 * k] -= self.q.x * v;
            out[2 * k + 1] -= self.q.y * v;
        }
    }

    /// The entries `(i, j, value)` of `R_rᵀR_r`, both triangles: up to 16 for a row with two
    /// interior ends.
    pub fn normal_entries(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        let q = [self.q.x, self.q.y];
        let ends = [(self.from, -1.0), (self.to, 1.0)];
        ends.into_iter()
            .filter_map(|(a, sa)| a.map(|a| (a, sa)))
            .flat_map(move |(a, sa)| {
                ends.into_iter()
                    .filter_map(|(b, sb)| b.map(|b| (b, sb)))
                    .flat_map(move |(b, sb)| {
                        (0..2).flat_map(move |p| {
                            (0..2).map(move |c| (2 * a + p, 2 * b + c, sa * sb * q[p] * q[c]))
                        })
                    })
            })
    }
}

/// A direction in which one interior particle moves without changing any elongation: every
/// contact of the particle is perpendicular to it (it has none, one, or only collinear ones),
/// so `R` has the null vector that moves this particle alone along `direction`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeDirection {
    /// The interior index of the particle (its unknowns are `2k` and `2k + 1`).
    pub unknown: usize,
    /// The unit direction.
    pub direction: Vector2<f64>,
}

/// Contacts within this angle squared (relative) of collinear count as collinear: a direction
/// they leave free to rounding is free for the factorizations too.
const COLLINEAR: f64 = 1e-16;

/// The nondimensionalized QP `min 1/2 κ|θ|² - δ·θ`, `θ = R z + a >= 0`, as plain arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct Export {
    /// Row of each entry of `R`.
    pub rows: Vec<i64>,
    /// Column of each entry of `R`.
    pub cols: Vec<i64>,
    /// Value of each entry of `R`.
    pub values: Vec<f64>,
    /// `(rows, 2 n)`.
    pub shape: [i64; 2],
    /// The elongations the walls impose, per row, in units of `length_scale`.
    pub a: Vec<f64>,
    /// The scaled pre-stress per row.
    pub delta: Vec<f64>,
    /// The objective's curvature.
    pub kappa: f64,
    /// The unit of `a`, `θ` and `z`: the largest wall displacement.
    pub length_scale: f64,
    /// The pre-stress scale.
    pub d: f64,
    /// The contact `(i, j)` of each row.
    pub edges: Vec<[i64; 2]>,
    /// The particle of each pair of columns `(2k, 2k + 1)`.
    pub interior: Vec<i64>,
}

/// The assembled, nondimensionalized problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Number of particles.
    pub particles: usize,
    /// Number of interior particles `n` (unknowns: `2n`).
    pub interior: usize,
    /// The centre of each interior particle, in interior order (what the fill-reducing
    /// ordering of [`crate::unstable::solver::ordering`] cuts along).
    pub positions: Vec<Vector2<f64>>,
    /// `q_e` for every edge.
    pub directions: Vec<Vector2<f64>>,
    /// The rows of `R` (edges with an interior end), in edge order.
    pub rows: Vec<Row>,
    /// For each edge, its row in `rows`, or `None` for boundary-boundary edges.
    pub row_of_edge: Vec<Option<usize>>,
    /// `a_e` for every edge, physical units.
    pub a: Vec<f64>,
    /// For edges joining two boundary particles, the boundary-feasibility tolerance of `a_e`
    /// ([`Boundary::feasibility_tolerance`], physical units): `|a_e|` at most this is zero. Zero
    /// for edges with a row.
    pub a_tolerance: Vec<f64>,
    /// `d_e = d δ_e` for every edge (zero without pre-stress), physical units.
    pub target: Vec<f64>,
    /// `ã` on the rows.
    pub a_scaled: Vec<f64>,
    /// `δ̃` on the rows.
    pub delta_scaled: Vec<f64>,
    /// `κ = min(s/d, 1)` with pre-stress, 1 without.
    pub kappa: f64,
    /// The length scale `s`.
    pub scale: f64,
    /// `d`.
    pub d: f64,
    /// Whether the pre-stress is on.
    pub prestress: bool,
}

impl Problem {
    /// The free directions of single particles ([`FreeDirection`]): for each interior particle,
    /// the eigenvectors of `Σ q qᵀ` over its rows whose eigenvalue is zero to rounding.
    ///
    /// # Runtime
    /// `O(E)`.
    pub fn free_directions(&self) -> Vec<FreeDirection> {
        let mut gram = vec![[0.0f64; 3]; self.interior];
        for row in &self.rows {
            for k in [row.from, row.to].into_iter().flatten() {
                let g = &mut gram[k];
                g[0] += row.q.x * row.q.x;
                g[1] += row.q.x * row.q.y;
                g[2] += row.q.y * row.q.y;
            }
        }
        let mut free = Vec::new();
        for (k, &[xx, xy, yy]) in gram.iter().enumerate() {
            let half = 0.5 * (xx + yy);
            let spread = (0.25 * (xx - yy).powi(2) + xy * xy).sqrt();
            let (large, small) = (half + spread, (half - spread).max(0.0));
            if large == 0.0 {
                for direction in [Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0)] {
                    free.push(FreeDirection {
                        unknown: k,
                        direction,
                    });
                }
            } else if small <= COLLINEAR * large {
                // The eigenvector of `small`: perpendicular to that of `large`.
                let along = if xx >= yy {
                    Vector2::new(large - yy, xy)
                } else {
                    Vector2::new(xy, large - xx)
                };
                let along = along.normalize();
                free.push(FreeDirection {
                    unknown: k,
                    direction: Vector2::new(-along.y, along.x),
                });
            }
        }
        free
    }

    /// `z` without its components along `free` (the minimum-norm displacement of the same
    /// elongations).
    pub fn without_free(&self, z: &mut [f64], free: &[FreeDirection]) {
        for f in free {
            let (x, y) = (2 * f.unknown, 2 * f.unknown + 1);
            let along = z[x] * f.direction.x + z[y] * f.direction.y;
            z[x] -= along * f.direction.x;
            z[y] -= along * f.direction.y;
        }
    }

    /// The same constraints with no objective (`κ = 0`, `δ = 0`): A1's feasibility problem,
    /// whose solutions are the points of `R z + a >= 0`.
    pub fn without_objective(&self) -> Problem {
        Problem {
            kappa: 0.0,
            delta_scaled: vec![0.0; self.rows.len()],
            ..self.clone()
        }
    }

    /// Assembles the problem.
    ///
    /// # Runtime
    /// `O(E)`.
    pub fn assemble(
        packing: &Packing,
        graph: &ContactGraph,
        boundary: &Boundary,
        delta: &[f64],
        model: &ModelSpec,
        effects: &Effects,
    ) -> Self {
        let directions = graph.directions(&packing.centres);
        let scale = boundary.motion_scale(packing.mean_radius());
        let mut rows = Vec::with_capacity(graph.edge_count());
        let mut row_of_edge = vec![None; graph.edge_count()];
        let mut a = Vec::with_capacity(graph.edge_count());
        let mut a_tolerance = vec![0.0; graph.edge_count()];
        for (e, &[i, j]) in graph.edges().iter().enumerate() {
            let q = directions[e];
            a.push(boundary.imposed_elongation(i, j, &q));
            let (from, to) = (boundary.column[i], boundary.column[j]);
            if from.is_none() && to.is_none() {
                a_tolerance[e] = boundary.feasibility_tolerance(&packing.centres, i, j, scale);
            } else {
                row_of_edge[e] = Some(rows.len());
                rows.push(Row {
                    edge: e,
                    from,
                    to,
                    q,
                });
            }
        }
        let target: Vec<f64> = if effects.prestress {
            delta.iter().map(|&x| model.d * x).collect()
        } else {
            vec![0.0; graph.edge_count()]
        };
        let (kappa, delta_scaled) = if effects.prestress {
            // Divide by max(1, s/d): κ = min(s/d, 1), δ̃ = δ min(1, d/s), each ratio formed
            // the way it is at most 1 (s/d itself overflows for a subnormal d).
            let (kappa, factor) = if scale <= model.d {
                (scale / model.d, 1.0)
            } else {
                (1.0, model.d / scale)
            };
            (kappa, rows.iter().map(|r| delta[r.edge] * factor).collect())
        } else {
            (1.0, vec![0.0; rows.len()])
        };
        let a_scaled = rows.iter().map(|r| a[r.edge] / scale).collect();
        Problem {
            particles: packing.len(),
            interior: boundary.interior.len(),
            positions: boundary
                .interior
                .iter()
                .map(|&i| packing.centres[i].coords)
                .collect(),
            directions,
            rows,
            row_of_edge,
            a,
            a_tolerance,
            target,
            a_scaled,
            delta_scaled,
            kappa,
            scale,
            d: model.d,
            prestress: effects.prestress,
        }
    }

    /// The same problem with the wall motion multiplied by `fraction` (a load step). The length
    /// scale stays that of the full motion, so that the answers of successive steps are
    /// comparable and warm-start one another.
    pub fn with_motion_fraction(&self, fraction: f64) -> Self {
        let mut p = self.clone();
        p.a.iter_mut().for_each(|v| *v *= fraction);
        p.a_scaled.iter_mut().for_each(|v| *v *= fraction);
        p
    }

    /// Number of unknowns `2n`.
    pub fn unknowns(&self) -> usize {
        2 * self.interior
    }

    /// `R z̃ + ã` on the rows.
    pub fn theta(&self, z: &[f64]) -> Vec<f64> {
        let mut t = self.r_mul(z);
        t.iter_mut().zip(&self.a_scaled).for_each(|(t, a)| *t += a);
        t
    }

    /// `R z` on the rows (without `ã`): the change of `θ̃` along `z`.
    pub fn r_mul(&self, z: &[f64]) -> Vec<f64> {
        self.rows.iter().map(|r| r.dot(z)).collect()
    }

    /// `Rᵀ y` for `y` on the rows.
    pub fn rt_mul(&self, y: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.unknowns()];
        for (r, &v) in self.rows.iter().zip(y) {
            r.add_to(v, &mut out);
        }
        out
    }

    /// `Rᵀ W R x` for weights `W` per row: the product with the normal matrix that
    /// [`crate::solver::normal::NormalMatrix`] holds for the same weights.
    pub fn normal_mul(&self, weights: &[f64], x: &[f64]) -> Vec<f64> {
        let wrx: Vec<f64> = self
            .r_mul(x)
            .iter()
            .zip(weights)
            .map(|(a, w)| a * w)
            .collect();
        self.rt_mul(&wrx)
    }

    /// The problem as plain arrays, for other solvers: what `granet export` writes and
    /// Python's `Scene.problem()` returns.
    pub fn export(&self, graph: &ContactGraph, boundary: &Boundary) -> Export {
        let triplets = self.r_triplets();
        Export {
            rows: triplets.iter().map(|t| t.0 as i64).collect(),
            cols: triplets.iter().map(|t| t.1 as i64).collect(),
            values: triplets.iter().map(|t| t.2).collect(),
            shape: [self.rows.len() as i64, self.unknowns() as i64],
            a: self.a_scaled.clone(),
            delta: self.delta_scaled.clone(),
            kappa: self.kappa,
            length_scale: self.scale,
            d: self.d,
            edges: self
                .rows
                .iter()
                .map(|r| graph.edges()[r.edge].map(|i| i as i64))
                .collect(),
            interior: boundary.interior.iter().map(|&i| i as i64).collect(),
        }
    }

    /// The entries `(row, column, value)` of `R`.
    pub fn r_triplets(&self) -> Vec<(usize, usize, f64)> {
        let mut t = Vec::with_capacity(4 * self.rows.len());
        for (row, r) in self.rows.iter().enumerate() {
            if let Some(k) = r.from {
                t.push((row, 2 * k, -r.q.x));
                t.push((row, 2 * k + 1, -r.q.y));
            }
            if let Some(k) = r.to {
                t.push((row, 2 * k, r.q.x));
                t.push((row, 2 * k + 1, r.q.y));
            }
        }
        t
    }

    /// The entries of one triangle of `RᵀR` (`upper`: row <= column), duplicates not summed.
    pub fn normal_triplets(&self, upper: bool) -> Vec<(usize, usize, f64)> {
        self.weighted_normal_triplets(&vec![1.0; self.rows.len()], upper)
    }

    /// The entries of one triangle of `Σ_r w_r R_rᵀR_r`, duplicates not summed: the same
    /// pattern for every positive `w`.
    pub fn weighted_normal_triplets(
        &self,
        weights: &[f64],
        upper: bool,
    ) -> Vec<(usize, usize, f64)> {
        let mut t = Vec::with_capacity(10 * self.rows.len());
        for (row, &w) in self.rows.iter().zip(weights) {
            for (i, j, v) in row.normal_entries() {
                if (upper && i <= j) || (!upper && i >= j) {
                    t.push((i, j, w * v));
                }
            }
        }
        t
    }

    /// Interior displacements in physical units from `z̃`, scattered to every particle together
    /// with the prescribed boundary displacements.
    pub fn displacements(&self, boundary: &Boundary, z: &[f64]) -> Vec<Vector2<f64>> {
        (0..self.particles)
            .map(|i| match boundary.column[i] {
                Some(k) => Vector2::new(z[2 * k], z[2 * k + 1]) * self.scale,
                None => boundary.prescribed[i],
            })
            .collect()
    }

    /// Elongations of every edge in physical units, from the row values `θ̃`.
    pub fn elongations(&self, theta_rows: &[f64]) -> Vec<f64> {
        self.row_of_edge
            .iter()
            .enumerate()
            .map(|(e, row)| match row {
                Some(r) => theta_rows[*r] * self.scale,
                None => self.a[e],
            })
            .collect()
    }

    /// The energy `Q = 1/2 d⁻³ Σ_e (θ_e - d_e)²` over every edge, physical units, computed as
    /// `1/2 d⁻¹ Σ_e (θ_e/d - d_e/d)²` so that it stays finite wherever `Q` is representable
    /// (`d⁻³` alone overflows below d ≈ 6e-103 and `d_e²` above d ≈ 1e154).
    pub fn energy(&self, elongations: &[f64]) -> f64 {
        let sum: f64 = elongations
            .iter()
            .zip(&self.target)
            .map(|(t, d)| {
                let r = t / self.d - d / self.d;
                r * r
            })
            .sum();
        0.5 * sum / self.d
    }

    /// The factor from the scaled multipliers `λ̃` to the reaction `μ = d⁻³ λ` (energy units):
    /// `(s/d) / (κ d²)`, i.e. `1/d²` when `κ = s/d` and `s/d³` when `κ = 1`.
    pub fn reaction_factor(&self) -> f64 {
        if self.prestress {
            // κ = s/d when s <= d; otherwise κ = 1 and the factor is s/d³.
            if self.scale <= self.d {
                1.0 / (self.d * self.d)
            } else {
                self.scale / self.d.powi(3)
            }
        } else {
            self.scale / self.d.powi(3)
        }
    }
}

/// Builds a CSC matrix from triplets, summing duplicates.
pub fn csc_from_triplets(m: usize, n: usize, mut t: Vec<(usize, usize, f64)>) -> Csc {
    t.sort_unstable_by_key(|x| (x.1, x.0));
    let mut colptr = vec![0usize; n + 1];
    let mut rowval = Vec::with_capacity(t.len());
    let mut nzval: Vec<f64> = Vec::with_capacity(t.len());
    let mut last: Option<(usize, usize)> = None;
    for (r, c, v) in t {
        if last == Some((r, c)) {
            *nzval.last_mut().expect("a previous entry") += v;
        } else {
            rowval.push(r);
            nzval.push(v);
            colptr[c + 1] += 1;
            last = Some((r, c));
        }
    }
    for c in 0..n {
        colptr[c + 1] += colptr[c];
    }
    clarabel::algebra::CscMatrix::new(m, n, colptr, rowval, nzval)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two interior ends far from the origin, a small exact relative displacement: `R_r z` is
    /// `q · (z_j - z_i)` to one rounding of the result. Formed as `q · z_j - q · z_i` it was
    /// off by about `ε |z|` (here 1.9e-10, a relative error of 1.1e-4).
    #[test]
    fn a_row_is_rounded_relative_to_the_relative_displacement() {
        let q = Vector2::new(0.6, 0.8);
        let row = Row {
            edge: 0,
            from: Some(0),
            to: Some(1),
            q,
        };
        let (far, d) = (1.0e6, 2f64.powi(-20));
        let z = [far, far, far + d, far - 3.0 * d];
        let exact = q.x * d - q.y * 3.0 * d;
        let got = row.dot(&z);
        assert!(
            (got - exact).abs() <= 2.0 * f64::EPSILON * exact.abs(),
            "{got:e} against {exact:e}"
        );
        let boundary = Row { from: None, ..row };
        assert_eq!(boundary.dot(&z), q.x * z[2] + q.y * z[3]);
        let other = Row { to: None, ..row };
        assert_eq!(other.dot(&z), -(q.x * z[0] + q.y * z[1]));
    }
}
