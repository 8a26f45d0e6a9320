//! Metric hypotheses: A3 (no gap between moving boundary disks wide enough for a disk), the
//! generic pre-stress of eq. (5.16), and, after a solve, that no new contacts form.

use nalgebra::{Point2, Vector2};

use super::witness::{self, Gap, NonGeneric};
use super::{fails, holds, list, undecided, LIST_LIMIT};
use crate::checks::Check;
use crate::model::build::Built;

/// Relative tolerance of [`generic_prestress`]: `v_i` counts as zero when
/// `|v_i| <= GENERIC_TOLERANCE · Σ_j δ_ij`, and as parallel to `q_ij` when the sine of the
/// angle between them is at most `GENERIC_TOLERANCE`.
pub const GENERIC_TOLERANCE: f64 = 1e-9;

/// Relative tolerance of [`no_new_contacts`]: two disks overlap when
/// `|y_i - y_j| < (a_i + a_j)(1 - OVERLAP_TOLERANCE)`.
pub const OVERLAP_TOLERANCE: f64 = 1e-12;

/// `a3_gaps` (A3, with the paper's typo `x_i` for `x_j` corrected): for every pair of boundary
/// disks in contact, `|(x_i + u_i) - (x_j + u_j)| <= a_i + a_j + min_k a_k` under the prescribed
/// wall motions: no gap between them lets a disk through.
///
/// Certificate and witness alike: the widest gap, its edge, and the smallest radius; a `false`
/// also lists the offending edges.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(5, 4, 0.5, 0.0, 0, 1e4)?;
/// let built = granet::Built::new(&scene)?;
/// assert_eq!(granet::unstable::checks::geometry::a3_gaps(&built).holds, Some(true));
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// `O(E)`.
pub fn a3_gaps(built: &Built) -> Check {
    let c = &built.packing.centres;
    let r = &built.packing.radii;
    let u = &built.boundary.prescribed;
    let b = &built.boundary;
    let min_r = built.packing.min_radius();
    let mut widest: Option<([usize; 2], f64)> = None;
    let mut bad = Vec::new();
    let mut bad_count = 0;
    let mut pairs = 0;
    for &[i, j] in built.graph.edges() {
        if !(b.is_boundary(i) && b.is_boundary(j)) {
            continue;
        }
        pairs += 1;
        let gap = ((c[i] + u[i]) - (c[j] + u[j])).norm() - (r[i] + r[j]);
        if widest.is_none_or(|(_, g)| gap > g) {
            widest = Some(([i, j], gap));
        }
        if gap > min_r {
            bad_count += 1;
            if bad.len() < LIST_LIMIT {
                bad.push(Gap { edge: [i, j], gap });
            }
        }
    }
    let Some((edge, gap)) = widest else {
        return holds(
            witness::A3Gaps {
                count: None,
                edges: None,
                min_radius: None,
                pairs: 0,
                widest: None,
            },
            "no two boundary disks are in contact: A3 holds vacuously".into(),
        );
    };
    let mut w = witness::A3Gaps {
        count: None,
        edges: None,
        min_radius: Some(min_r),
        pairs,
        widest: Some(Gap { edge, gap }),
    };
    if bad_count > 0 {
        w.count = Some(bad_count);
        w.edges = Some(bad);
        return fails(
            w,
            format!(
                "{bad_count} contact(s) between boundary disks open a gap wider than the smallest radius {min_r:.4e}: \
                 the widest is {gap:.4e} at edge {edge:?}"
            ),
        );
    }
    holds(
        w,
        format!(
            "the widest gap between boundary disks in contact after the wall motion is {gap:.4e} (edge {edge:?}), \
             at most the smallest radius {min_r:.4e}"
        ),
    )
}

/// The vertex closest to non-generic: `(margin, vertex, nearest edge, sine, relative norm)`.
type Closest = (f64, usize, Option<[usize; 2]>, f64, f64);

/// `generic_prestress` (eq. (5.16)): at every interior vertex, `v_i = Σ_j δ_ij q_ij` is neither
/// zero nor parallel to any incident `q_ij`, within [`GENERIC_TOLERANCE`].
///
/// Certificate: the vertex closest to failing and its margin. Witness: the vertex, and the edge
/// its `v_i` is parallel to (or `null` when `v_i` vanishes), with the measured sine and norm.
/// Uniform δ on a perfect hexagonal lattice gives `v_i = 0` at every vertex away from the
/// boundary: the non-generic case.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(5, 4, 0.5, 0.0, 0, 1e4)?;
/// let built = granet::Built::new(&scene)?;
/// assert_eq!(granet::unstable::checks::geometry::generic_prestress(&built).holds, Some(true));
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// `O(E)`.
pub fn generic_prestress(built: &Built) -> Check {
    let c = &built.packing.centres;
    let delta = &built.delta;
    if delta.len() != built.graph.edge_count() {
        return undecided(format!(
            "{} values of δ for {} edges",
            delta.len(),
            built.graph.edge_count()
        ));
    }
    let mut bad = Vec::new();
    let mut bad_count = 0;
    let mut closest: Option<Closest> = None;
    for &i in &built.boundary.interior {
        let inc = built.graph.incident(i);
        if inc.is_empty() {
            continue;
        }
        let mut v = Vector2::zeros();
        let mut weight = 0.0;
        for &(j, e) in inc {
            v += delta[e] * (c[j] - c[i]).normalize();
            weight += delta[e];
        }
        let norm = v.norm();
        let rel = norm / weight;
        let (mut sine, mut along) = (f64::INFINITY, None);
        if rel > GENERIC_TOLERANCE {
            for &(j, _) in inc {
                let q = (c[j] - c[i]).normalize();
                let s = (v.x * q.y - v.y * q.x).abs() / norm;
                if s < sine {
                    sine = s;
                    along = Some([i.min(j), i.max(j)]);
                }
            }
        }
        let margin = rel.min(sine);
        if closest.is_none_or(|m| margin < m.0) {
            closest = Some((margin, i, along, sine, rel));
        }
        if margin <= GENERIC_TOLERANCE {
            bad_count += 1;
            if bad.len() < LIST_LIMIT {
                bad.push(NonGeneric {
                    edge: along,
                    norm: rel,
                    sine: (rel > GENERIC_TOLERANCE).then_some(sine),
                    vertex: i,
                });
            }
        }
    }
    let Some((margin, vertex, edge, sine, rel)) = closest else {
        return holds(
            witness::GenericPrestress::Vacuous { interior: 0 },
            "no interior vertex has an edge: nothing to check".into(),
        );
    };
    if bad_count > 0 {
        let first = bad[0].vertex;
        return fails(
            witness::GenericPrestress::Failure {
                count: bad_count,
                tolerance: GENERIC_TOLERANCE,
                vertices: bad,
            },
            format!(
                "at {bad_count} interior vertex(es) v_i = Σ δ_ij q_ij vanishes or is parallel to an incident edge \
                 (relative tolerance {GENERIC_TOLERANCE:e}); first: vertex {first}"
            ),
        );
    }
    holds(
        witness::GenericPrestress::Closest {
            closest: NonGeneric {
                edge,
                norm: rel,
                sine: Some(sine),
                vertex,
            },
            margin,
            tolerance: GENERIC_TOLERANCE,
        },
        format!(
            "at every interior vertex v_i is non-zero and not parallel to an incident edge; the closest call is vertex \
             {vertex} with margin {margin:.3e} (tolerance {GENERIC_TOLERANCE:e})"
        ),
    )
}

/// `no_new_contacts`, checked after a solve: no two disks that are not joined by an edge of Γ
/// overlap in the deformed configuration `y_i = x_i + u_i` (the paper's standing assumption that
/// contacts may break but none form), within [`OVERLAP_TOLERANCE`].
///
/// `displacements` are those of every particle, in input order (boundary ones as prescribed).
/// Witness: the deepest overlapping pair with its overlap, the first pairs found, the count,
/// and whether the pair overlapped already in the reference configuration. Certificate: the
/// smallest clearance `|y_i - y_j| - (a_i + a_j)` over the non-adjacent pairs that are closer
/// than a largest diameter (`null` when there are none).
///
/// # Examples
/// ```
/// use nalgebra::Vector2;
/// let scene = granet::unstable::checks::construct::regular_scene(5, 4, 0.5, 0.0, 0, 1e4)?;
/// let built = granet::Built::new(&scene)?;
/// let still = vec![Vector2::zeros(); built.packing.len()];
/// assert_eq!(granet::unstable::checks::no_new_contacts(&built, &still).holds, Some(true));
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// `O(N)` expected for radii of similar size: a counting sort of the deformed centres into a
/// uniform grid of cells one largest diameter wide, then the pairs in neighbouring cells.
pub fn no_new_contacts(built: &Built, displacements: &[Vector2<f64>]) -> Check {
    let n = built.packing.len();
    if displacements.len() != n {
        return undecided(format!(
            "{} displacements for {n} particles",
            displacements.len()
        ));
    }
    if displacements
        .iter()
        .any(|u| !u.x.is_finite() || !u.y.is_finite())
    {
        return undecided("the displacements are not finite".into());
    }
    let r = &built.packing.radii;
    let y: Vec<Point2<f64>> = built
        .packing
        .centres
        .iter()
        .zip(displacements)
        .map(|(x, u)| x + u)
        .collect();
    let mut clearance: Option<([usize; 2], f64)> = None;
    let mut overlaps: Vec<([usize; 2], f64)> = Vec::new();
    for_close_pairs(&y, r, 1.0, |i, j, dist| {
        if built.graph.edge_id(i, j).is_some() {
            return;
        }
        let gap = dist - (r[i] + r[j]);
        if clearance.is_none_or(|(_, g)| gap < g) {
            clearance = Some(([i, j], gap));
        }
        if dist < (r[i] + r[j]) * (1.0 - OVERLAP_TOLERANCE) {
            overlaps.push(([i, j], gap));
        }
    });
    if !overlaps.is_empty() {
        overlaps.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        let ([i, j], gap) = overlaps[0];
        let reference = (built.packing.centres[i] - built.packing.centres[j]).norm() < r[i] + r[j];
        let pairs: Vec<[usize; 2]> = overlaps.iter().map(|o| o.0).collect();
        return fails(
            witness::NoNewContacts::Overlaps {
                already_in_reference: reference,
                count: overlaps.len(),
                overlap: -gap,
                pair: [i, j],
                pairs: list(&pairs, LIST_LIMIT),
            },
            format!(
                "{} pair(s) of disks that are not in contact in Γ overlap after the deformation; the deepest is \
                 ({i}, {j}) by {:.3e}{}",
                overlaps.len(),
                -gap,
                if reference { " (they overlapped already before it)" } else { "" }
            ),
        );
    }
    let cert = witness::NoNewContacts::Clear {
        closest: clearance.map(|(pair, clearance)| witness::Clearance { clearance, pair }),
    };
    holds(
        cert,
        match clearance {
            Some((p, g)) => format!(
                "no two disks outside Γ overlap after the deformation; the closest pair {p:?} keeps a clearance of {g:.3e}"
            ),
            None => "no two disks outside Γ come within a largest diameter of each other".into(),
        },
    )
}

/// Calls `f(i, j, |p_i - p_j|)` (with `i < j`) for every pair closer than `2 · max a · factor`,
/// a superset of the pairs with `|p_i - p_j| < (a_i + a_j) · factor`.
///
/// A uniform grid of cells `2 · max a · factor` wide, bucketed by a counting sort when the grid
/// has at most `4N` cells (packings) and by a comparison sort otherwise.
pub(crate) fn for_close_pairs(
    points: &[Point2<f64>],
    radii: &[f64],
    factor: f64,
    mut f: impl FnMut(usize, usize, f64),
) {
    let n = points.len();
    if n < 2 {
        return;
    }
    let max_r = radii.iter().copied().fold(0.0, f64::max);
    let cell = 2.0 * max_r * factor;
    if !(cell > 0.0 && cell.is_finite()) {
        return;
    }
    let grid = Grid::of(points, cell);
    let (kx, ky) = grid.key(&Point2::new(grid.hi[0], grid.hi[1]));
    let (wx, wy) = (kx.saturating_add(1), ky.saturating_add(1));
    if wx > 0 && wy > 0 && (wx as f64) * (wy as f64) <= 4.0 * n as f64 + 16.0 {
        dense_close_pairs(points, &grid, (wx as usize, wy as usize), &mut f);
    } else {
        sparse_close_pairs(points, &grid, &mut f);
    }
}

/// The cells of [`for_close_pairs`]: `cell` wide, from the points' lower left corner.
struct Grid {
    /// The points' lower left corner.
    lo: [f64; 2],
    /// Their upper right corner.
    hi: [f64; 2],
    /// A cell's side.
    cell: f64,
}

impl Grid {
    /// The grid of cells `cell` wide over `points`.
    fn of(points: &[Point2<f64>], cell: f64) -> Self {
        let (mut lo_x, mut lo_y, mut hi_x, mut hi_y) = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for p in points {
            lo_x = lo_x.min(p.x);
            lo_y = lo_y.min(p.y);
            hi_x = hi_x.max(p.x);
            hi_y = hi_y.max(p.y);
        }
        Grid {
            lo: [lo_x, lo_y],
            hi: [hi_x, hi_y],
            cell,
        }
    }

    /// The cell of `p`. Saturating casts: absurd extents put everything in few cells, slow
    /// but safe.
    fn key(&self, p: &Point2<f64>) -> (i64, i64) {
        (
            ((p.x - self.lo[0]) / self.cell).floor() as i64,
            ((p.y - self.lo[1]) / self.cell).floor() as i64,
        )
    }
}

/// The close pairs on a grid of `wx × wy` cells (at most about `4N`), bucketed by a counting
/// sort: each cell against itself and its four neighbours "after" it.
fn dense_close_pairs(
    points: &[Point2<f64>],
    grid: &Grid,
    (wx, wy): (usize, usize),
    f: &mut impl FnMut(usize, usize, f64),
) {
    let cell = grid.cell;
    let mut start = vec![0u32; wx * wy + 1];
    let cells: Vec<usize> = points
        .iter()
        .map(|p| {
            let (a, b) = grid.key(p);
            (b as usize).min(wy - 1) * wx + (a as usize).min(wx - 1)
        })
        .collect();
    for &c in &cells {
        start[c + 1] += 1;
    }
    for c in 0..wx * wy {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut members = vec![0u32; points.len()];
    for (i, &c) in cells.iter().enumerate() {
        members[fill[c] as usize] = i as u32;
        fill[c] += 1;
    }
    let bucket =
        |x: usize, y: usize| &members[start[y * wx + x] as usize..start[y * wx + x + 1] as usize];
    for y in 0..wy {
        for x in 0..wx {
            let here = bucket(x, y);
            if here.is_empty() {
                continue;
            }
            for (k, &i) in here.iter().enumerate() {
                for &j in &here[k + 1..] {
                    emit(points, cell, i as usize, j as usize, f);
                }
            }
            for (dx, dy) in [(1i64, -1i64), (1, 0), (1, 1), (0, 1)] {
                let (ox, oy) = (x as i64 + dx, y as i64 + dy);
                if ox < 0 || oy < 0 || ox >= wx as i64 || oy >= wy as i64 {
                    continue;
                }
                for &i in here {
                    for &j in bucket(ox as usize, oy as usize) {
                        emit(points, cell, i as usize, j as usize, f);
                    }
                }
            }
        }
    }
}

/// The close pairs when the grid has too many cells to allocate: the points sorted by cell,
/// each occupied cell against itself and its four neighbours "after" it, found by binary search.
fn sparse_close_pairs(points: &[Point2<f64>], grid: &Grid, f: &mut impl FnMut(usize, usize, f64)) {
    let cell = grid.cell;
    let mut order: Vec<(i64, i64, u32)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let (a, b) = grid.key(p);
            (a, b, i as u32)
        })
        .collect();
    order.sort_unstable();
    let find = |cx: i64, cy: i64| -> &[(i64, i64, u32)] {
        let start = order.partition_point(|&(a, b, _)| (a, b) < (cx, cy));
        let len = order[start..].partition_point(|&(a, b, _)| (a, b) <= (cx, cy));
        &order[start..start + len]
    };
    let mut s = 0;
    while s < order.len() {
        let (cx, cy) = (order[s].0, order[s].1);
        let mut e = s;
        while e < order.len() && (order[e].0, order[e].1) == (cx, cy) {
            e += 1;
        }
        let here = &order[s..e];
        // Pairs within the cell, then with the four neighbours "after" it.
        for (k, &(_, _, i)) in here.iter().enumerate() {
            for &(_, _, j) in &here[k + 1..] {
                emit(points, cell, i as usize, j as usize, f);
            }
        }
        for (dx, dy) in [(1, -1), (1, 0), (1, 1), (0, 1)] {
            let other = find(cx.saturating_add(dx), cy.saturating_add(dy));
            for &(_, _, i) in here {
                for &(_, _, j) in other {
                    emit(points, cell, i as usize, j as usize, f);
                }
            }
        }
        s = e;
    }
}

fn emit(
    points: &[Point2<f64>],
    cell: f64,
    i: usize,
    j: usize,
    f: &mut impl FnMut(usize, usize, f64),
) {
    let d = (points[i] - points[j]).norm();
    if d < cell {
        f(i.min(j), i.max(j), d);
    }
}
