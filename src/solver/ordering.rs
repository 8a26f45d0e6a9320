//! The fill-reducing ordering of the normal matrix `Rᵀ W R`: geometric nested dissection.
//!
//! The normal matrix couples the two unknowns of an interior particle with those of its
//! interior neighbours, so its graph is the contact graph on the interior particles, a planar
//! graph with coordinates. Nested dissection (George 1973; Lipton, Rose and Tarjan 1979) cuts
//! it at the median of the wider extent, numbers the two halves recursively and the separator
//! (the particles of one half with a neighbour in the other) last. On a planar mesh of `n`
//! nodes that gives `O(n log n)` fill and `O(n^{3/2})` flops, the optimum, where minimum degree
//! (faer's AMD) is known to give more fill as `n` grows. The geometry only decides where to
//! cut; the separator is taken from the graph, so the ordering is valid for any coordinates,
//! and worse ones only cost fill.
//!
//! `granet bench ordering` measures the factor's size and time against AMD.

use nalgebra::Vector2;

use crate::model::problem::Problem;

/// Sub-graphs this small are numbered as they are. Measured at N = 10⁵ (`granet bench
/// ordering --sizes 100000`, hex, rebuilt with each leaf size): leaves of 8, 16, 48, 200
/// particles give 20.8, 20.9, 22.0, 29.8 million factor entries and 0.37, 0.37, 0.45, 0.56 s
/// per numeric factorization.
const LEAF: usize = 16;

/// Which fill-reducing ordering the Cholesky factorization of the normal matrix uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Ordering {
    /// Geometric nested dissection of the interior contact graph ([`nested_dissection`]).
    #[default]
    NestedDissection,
    /// faer's approximate minimum degree.
    Amd,
}

/// The interior-particle adjacency of `problem` in compressed form: the neighbours of `k` are
/// `targets[starts[k]..starts[k + 1]]`.
struct Adjacency {
    starts: Vec<usize>,
    targets: Vec<usize>,
}

impl Adjacency {
    fn new(problem: &Problem) -> Self {
        let n = problem.interior;
        let mut starts = vec![0usize; n + 1];
        for row in &problem.rows {
            if let (Some(i), Some(j)) = (row.from, row.to) {
                starts[i + 1] += 1;
                starts[j + 1] += 1;
            }
        }
        for k in 0..n {
            starts[k + 1] += starts[k];
        }
        let mut fill = starts.clone();
        let mut targets = vec![0usize; starts[n]];
        for row in &problem.rows {
            if let (Some(i), Some(j)) = (row.from, row.to) {
                targets[fill[i]] = j;
                fill[i] += 1;
                targets[fill[j]] = i;
                fill[j] += 1;
            }
        }
        Adjacency { starts, targets }
    }

    fn neighbours(&self, k: usize) -> &[usize] {
        &self.targets[self.starts[k]..self.starts[k + 1]]
    }
}

/// The nested-dissection order of the interior particles: `order[k]` is the particle numbered
/// `k`.
///
/// # Runtime
/// `O(n log n)` (a median selection and a pass over the edges per level).
pub fn nested_dissection(problem: &Problem) -> Vec<usize> {
    let adjacency = Adjacency::new(problem);
    let mut nodes: Vec<usize> = (0..problem.interior).collect();
    let mut order = Vec::with_capacity(problem.interior);
    let mut stamp = vec![0u32; problem.interior];
    let mut next = 0u32;
    dissect(
        &mut nodes,
        &problem.positions,
        &adjacency,
        &mut stamp,
        &mut next,
        &mut order,
    );
    order
}

fn dissect(
    nodes: &mut [usize],
    positions: &[Vector2<f64>],
    adjacency: &Adjacency,
    stamp: &mut [u32],
    next: &mut u32,
    order: &mut Vec<usize>,
) {
    if nodes.len() <= LEAF {
        order.extend_from_slice(nodes);
        return;
    }
    let (mut lo, mut hi) = (positions[nodes[0]], positions[nodes[0]]);
    for &v in nodes.iter() {
        lo = lo.inf(&positions[v]);
        hi = hi.sup(&positions[v]);
    }
    let axis = usize::from(hi.y - lo.y > hi.x - lo.x);
    let middle = nodes.len() / 2;
    nodes.select_nth_unstable_by(middle, |&a, &b| {
        positions[a][axis]
            .total_cmp(&positions[b][axis])
            .then(a.cmp(&b))
    });
    *next += 1;
    let mark = *next;
    let (left, right) = nodes.split_at_mut(middle);
    for &v in right.iter() {
        stamp[v] = mark;
    }
    // Move the separator (left particles with a right neighbour) to the end of `left`.
    let mut inner = 0;
    for k in 0..left.len() {
        let v = left[k];
        if !adjacency.neighbours(v).iter().any(|&w| stamp[w] == mark) {
            left.swap(inner, k);
            inner += 1;
        }
    }
    let (left_inner, separator) = left.split_at_mut(inner);
    let separator = separator.to_vec();
    dissect(left_inner, positions, adjacency, stamp, next, order);
    dissect(right, positions, adjacency, stamp, next, order);
    order.extend_from_slice(&separator);
}

/// The permutation of the unknowns (`perm[k]` is the unknown numbered `k`) and its inverse for
/// `ordering`, or `None` for AMD (faer computes that itself).
pub fn unknown_permutation(
    problem: &Problem,
    ordering: Ordering,
) -> Option<(Vec<usize>, Vec<usize>)> {
    match ordering {
        Ordering::Amd => None,
        Ordering::NestedDissection => {
            let order = nested_dissection(problem);
            let forward: Vec<usize> = order.iter().flat_map(|&p| [2 * p, 2 * p + 1]).collect();
            let mut inverse = vec![0usize; forward.len()];
            for (k, &u) in forward.iter().enumerate() {
                inverse[u] = k;
            }
            Some((forward, inverse))
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::{Built, Scene};

    /// The default shear box with `side × side` particles, assembled.
    pub(crate) fn problem(side: usize) -> Problem {
        let mut scene = Scene::default_scene();
        if let Some(crate::model::scene::Generator::Hex { nx, ny, .. }) =
            &mut scene.packing.generator
        {
            *nx = side;
            *ny = side;
        }
        Built::new(&scene).unwrap().assemble(&scene)
    }

    #[test]
    fn the_order_is_a_permutation_of_the_interior() {
        let p = problem(40);
        let order = nested_dissection(&p);
        let mut seen = vec![false; p.interior];
        for &v in &order {
            assert!(!seen[v], "particle {v} numbered twice");
            seen[v] = true;
        }
        assert!(seen.iter().all(|&s| s), "every particle is numbered");
        let (forward, inverse) = unknown_permutation(&p, Ordering::NestedDissection).unwrap();
        assert_eq!(forward.len(), p.unknowns());
        assert!((0..forward.len()).all(|k| inverse[forward[k]] == k));
    }

    #[test]
    fn degenerate_coordinates_still_give_a_permutation() {
        let mut p = problem(20);
        for x in &mut p.positions {
            *x = Vector2::zeros();
        }
        let mut order = nested_dissection(&p);
        order.sort_unstable();
        assert_eq!(order, (0..p.interior).collect::<Vec<_>>());
    }
}
