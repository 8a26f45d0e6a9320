//! Regular triangulation (Def. 4.2 of the paper): sequential triangles (i), boundary adjacency
//! (ii), cell connectivity (iii, Def. 4.1), and the greedy Γ_max of the proof of Prop. 4.3.

use std::collections::VecDeque;

use super::planar::Embedding;
use super::predicates::orient2d;
use super::witness::{
    self, Components, LoneBoundaryContact, LoneReason, OrderRule, SeedClosure, SequentialFailure,
    TriangleOrder, VertexEdges,
};
use super::{fails, holds, list, undecided, CERTIFICATE_LIMIT, LIST_LIMIT};
use crate::checks::Check;
use crate::model::build::Built;
use crate::model::graph::ContactGraph;

/// The largest number of interior vertices for which [`cell_connected`] runs its exact search.
pub const CELL_EXACT_LIMIT: usize = 1_000_000;

/// The most search nodes [`cell_connected`] visits before it gives up (`null`).
pub const CELL_NODE_BUDGET: u64 = 10_000_000;

/// The most elementary steps [`sequential_triangles`] spends on a graph that is not a
/// triangulation (enumerating 3-cycles and growing from seeds) before it gives up (`null`).
pub const SEQUENTIAL_BUDGET: u64 = 200_000_000;

/// `sequential_triangles` (Def. 4.2(i)): Γ is the union of triangles added one at a time, each
/// sharing at least two vertices with the ones before.
///
/// For a triangulation of a convex polygon (a triangulated disk) the triangles are its faces
/// and a breadth-first search of the dual graph (faces sharing an edge) gives the order; a disk
/// always passes. Otherwise the triangles are the 3-cycles of Γ, and from a seed triangle the
/// closure adds every triangle with two placed vertices; a seed inside an earlier closure that
/// fell short cannot do better (closures are monotone), so only the other seeds are tried. The
/// answer is exact either way.
///
/// Certificate: the order of triangles (in full up to [`CERTIFICATE_LIMIT`]). Witness: the edges
/// in no triangle, or the closures (triangle components) that cannot be joined, each with its
/// size and first triangle.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(5, 4, 0.5, 0.0, 0, 1e4)?;
/// let built = granet::Built::new(&scene)?;
/// let emb = granet::unstable::checks::planar::Embedding::new(&built.packing.centres, &built.graph);
/// let check = granet::unstable::checks::regular::sequential_triangles(&built, &emb);
/// assert_eq!(check.holds, Some(true));
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// `O(E)` for a triangulation. Otherwise `O(Σ deg²)` to list the 3-cycles and `O(T)` per
/// seed closure, `O(T²)` in the worst case, cut at [`SEQUENTIAL_BUDGET`] steps.
pub fn sequential_triangles(built: &Built, emb: &Embedding) -> Check {
    if emb.is_triangulation() {
        return sequential_faces(emb);
    }
    sequential_cycles(&built.graph)
}

fn sequential_faces(emb: &Embedding) -> Check {
    let t = emb.triangles().len();
    // A triangle has at most three neighbours across its edges.
    let mut adj: Vec<[u32; 3]> = vec![[u32::MAX; 3]; t];
    let mut push = |f: usize, g: usize| {
        if let Some(slot) = adj[f].iter_mut().find(|x| **x == u32::MAX) {
            *slot = g as u32;
        }
    };
    for (_, f, g) in emb.dual_edges() {
        push(f, g);
        push(g, f);
    }
    let mut seen = vec![false; t];
    let mut order = Vec::with_capacity(t);
    let mut queue = VecDeque::from([0usize]);
    seen[0] = true;
    while let Some(f) = queue.pop_front() {
        order.push(f);
        for &g in adj[f].iter().filter(|&&g| g != u32::MAX) {
            if !seen[g as usize] {
                seen[g as usize] = true;
                queue.push_back(g as usize);
            }
        }
    }
    if order.len() < t {
        // A triangulated disk has a connected dual; this is a safeguard, not an expected case.
        let lost: Vec<usize> = (0..t).filter(|&f| !seen[f]).collect();
        return fails(
            witness::SequentialTriangles::Failure(SequentialFailure::Components(Components {
                components: None,
                count: lost.len(),
                unreached_triangles: Some(list(&lost, LIST_LIMIT)),
                vertices: None,
            })),
            format!(
                "{} triangles share no edge path with triangle 0",
                lost.len()
            ),
        );
    }
    let cert = TriangleOrder {
        order: (t <= CERTIFICATE_LIMIT)
            .then(|| order.iter().map(|&f| emb.triangles()[f]).collect()),
        rule: OrderRule::BreadthFirst,
        seed: None,
        triangles: t,
    };
    holds(
        witness::SequentialTriangles::Order(cert),
        format!(
            "Γ is a triangulated disk: its {t} faces, in breadth-first order over shared edges, each share an \
             edge (two vertices) with the ones before"
        ),
    )
}

/// `sequential_triangles` of a graph that is not a triangulation: its 3-cycles, which must
/// cover it, and a seed whose closure places every vertex.
fn sequential_cycles(graph: &ContactGraph) -> Check {
    let mut cycles = match three_cycles(graph) {
        Ok(cycles) => cycles,
        Err(too_long) => return undecided(too_long),
    };
    if let Some(not_covered) = not_covered(graph, &cycles) {
        return not_covered;
    }
    seeded_closures(graph.vertex_count(), &cycles.tris, &mut cycles.work)
}

/// The 3-cycles of a graph and which edges they cover.
struct Cycles {
    /// The 3-cycles `[u, v, w]`, `u < v < w`.
    tris: Vec<[u32; 3]>,
    /// Per edge, whether a 3-cycle contains it.
    covered: Vec<bool>,
    /// The steps taken so far, counted against [`SEQUENTIAL_BUDGET`].
    work: u64,
}

/// Lists the 3-cycles of `graph` (`O(Σ deg²)`), or says why not once that takes more than
/// [`SEQUENTIAL_BUDGET`] steps.
fn three_cycles(graph: &ContactGraph) -> Result<Cycles, String> {
    let mut work: u64 = 0;
    let mut tris: Vec<[u32; 3]> = Vec::new();
    let mut covered = vec![false; graph.edge_count()];
    for u in 0..graph.vertex_count() {
        let nu = graph.incident(u);
        for (a, &(v, e_uv)) in nu.iter().enumerate() {
            if v <= u {
                continue;
            }
            for &(w, e_uw) in &nu[a + 1..] {
                work += 1;
                if w <= v {
                    continue;
                }
                if let Some(e_vw) = graph.edge_id(v, w) {
                    tris.push([u as u32, v as u32, w as u32]);
                    covered[e_uv] = true;
                    covered[e_uw] = true;
                    covered[e_vw] = true;
                }
            }
            if work > SEQUENTIAL_BUDGET {
                return Err(format!(
                    "listing the 3-cycles of Γ exceeds {SEQUENTIAL_BUDGET} steps (very high degrees)"
                ));
            }
        }
    }
    Ok(Cycles {
        tris,
        covered,
        work,
    })
}

/// The failed check when the 3-cycles leave an edge or a vertex of `graph` out (or there are
/// none): then Γ is no union of triangles.
fn not_covered(graph: &ContactGraph, cycles: &Cycles) -> Option<Check> {
    let uncovered: Vec<[usize; 2]> = (0..graph.edge_count())
        .filter(|&e| !cycles.covered[e])
        .map(|e| graph.edges()[e])
        .collect();
    let lonely: Vec<usize> = (0..graph.vertex_count())
        .filter(|&v| graph.incident(v).is_empty())
        .collect();
    if !cycles.tris.is_empty() && uncovered.is_empty() && lonely.is_empty() {
        return None;
    }
    Some(fails(
        witness::SequentialTriangles::Failure(SequentialFailure::NotCovered {
            count: uncovered.len(),
            edges: list(&uncovered, LIST_LIMIT),
            isolated_count: lonely.len(),
            isolated_vertices: list(&lonely, LIST_LIMIT),
        }),
        format!(
            "{} edge(s) and {} isolated vertex(es) of Γ lie in no triangle{}, so Γ is not a union of triangles",
            uncovered.len(),
            lonely.len(),
            uncovered
                .first()
                .map(|e| format!(" (first edge {e:?})"))
                .unwrap_or_default()
        ),
    ))
}

/// The triangles through each vertex, in compressed rows.
struct Through {
    /// Where each vertex's triangles start in `triangles`; `n + 1` entries.
    offsets: Vec<usize>,
    /// The triangles' indices, vertex by vertex.
    triangles: Vec<u32>,
}

impl Through {
    /// The triangles through each of the `n` vertices of `tris`.
    fn of(tris: &[[u32; 3]], n: usize) -> Self {
        let mut offsets = vec![0usize; n + 1];
        for t in tris {
            for &v in t {
                offsets[v as usize + 1] += 1;
            }
        }
        for v in 0..n {
            offsets[v + 1] += offsets[v];
        }
        let mut fill = offsets.clone();
        let mut triangles = vec![0u32; offsets[n]];
        for (k, t) in tris.iter().enumerate() {
            for &v in t {
                triangles[fill[v as usize]] = k as u32;
                fill[v as usize] += 1;
            }
        }
        Through { offsets, triangles }
    }

    /// The triangles through vertex `v`.
    fn vertex(&self, v: u32) -> &[u32] {
        &self.triangles[self.offsets[v as usize]..self.offsets[v as usize + 1]]
    }
}

/// Tries the closure of every seed triangle outside the earlier closures (closures are
/// monotone): holds when one places all `n` vertices, fails with the closures otherwise.
fn seeded_closures(n: usize, tris: &[[u32; 3]], work: &mut u64) -> Check {
    let through = Through::of(tris, n);
    let mut dominated = vec![false; tris.len()];
    let mut closures: Vec<(usize, usize, [u32; 3])> = Vec::new();
    let mut closure = Closure::new(n, tris.len());
    for seed in 0..tris.len() {
        if dominated[seed] {
            continue;
        }
        let (order, count) = closure.grow(seed, tris, &through, work);
        if *work > SEQUENTIAL_BUDGET {
            return undecided(format!(
                "the seeded closures exceed {SEQUENTIAL_BUDGET} steps; {} closure(s) fell short so far",
                closures.len()
            ));
        }
        if count == n {
            return closure_holds(tris, seed, &order);
        }
        for &k in &order {
            dominated[k] = true;
        }
        closures.push((count, order.len(), tris[seed]));
    }
    closures_fall_short(closures, n)
}

/// The scratch of one seed's closure, reset only where the previous closure wrote: `O(its
/// size)`, not `O(N)`.
struct Closure {
    /// Per vertex, whether it is placed.
    placed: Vec<bool>,
    /// Per triangle, how many of its vertices are placed.
    hits: Vec<u8>,
    /// Per triangle, whether it is in the closure.
    added: Vec<bool>,
    /// The vertices placed, to reset.
    placed_list: Vec<u32>,
    /// The triangles hit, to reset.
    hit_list: Vec<u32>,
}

impl Closure {
    /// The scratch for `n` vertices and `t` triangles.
    fn new(n: usize, t: usize) -> Self {
        Closure {
            placed: vec![false; n],
            hits: vec![0u8; t],
            added: vec![false; t],
            placed_list: Vec::new(),
            hit_list: Vec::new(),
        }
    }

    /// Undoes the previous closure where it wrote.
    fn reset(&mut self) {
        for &v in &self.placed_list {
            self.placed[v as usize] = false;
        }
        for &k in &self.hit_list {
            self.hits[k as usize] = 0;
            self.added[k as usize] = false;
        }
        self.placed_list.clear();
        self.hit_list.clear();
    }

    /// Places `v` (queued for its triangles) unless it is already placed.
    fn place(&mut self, v: u32, queue: &mut Vec<u32>) {
        if !self.placed[v as usize] {
            self.placed[v as usize] = true;
            self.placed_list.push(v);
            queue.push(v);
        }
    }

    /// The closure of `seed`: every triangle added once two of its vertices are placed. Returns
    /// the triangles in the order added and the number of vertices placed; `work` counts the
    /// steps.
    fn grow(
        &mut self,
        seed: usize,
        tris: &[[u32; 3]],
        through: &Through,
        work: &mut u64,
    ) -> (Vec<usize>, usize) {
        self.reset();
        let mut order = vec![seed];
        let mut queue: Vec<u32> = Vec::new();
        self.added[seed] = true;
        self.hit_list.push(seed as u32);
        for &v in &tris[seed] {
            self.place(v, &mut queue);
        }
        let mut count = 3;
        while let Some(v) = queue.pop() {
            for &k in through.vertex(v) {
                *work += 1;
                let k = k as usize;
                if self.hits[k] == 0 && k != seed {
                    self.hit_list.push(k as u32);
                }
                self.hits[k] += 1;
                if self.hits[k] >= 2 && !self.added[k] {
                    self.added[k] = true;
                    order.push(k);
                    for &w in &tris[k] {
                        if !self.placed[w as usize] {
                            count += 1;
                        }
                        self.place(w, &mut queue);
                    }
                }
            }
        }
        (order, count)
    }
}

/// The check that holds by the closure of `seed`, its triangles in `order` the certificate.
fn closure_holds(tris: &[[u32; 3]], seed: usize, order: &[usize]) -> Check {
    let cert = TriangleOrder {
        order: (order.len() <= CERTIFICATE_LIMIT).then(|| order.iter().map(|&k| tris[k]).collect()),
        rule: OrderRule::Closure,
        seed: Some(tris[seed]),
        triangles: tris.len(),
    };
    holds(
        witness::SequentialTriangles::Order(cert),
        format!(
            "Γ is not a triangulation, but its {} 3-cycles, added from seed {:?} each when two of its vertices \
             are placed, build all of Γ",
            tris.len(),
            tris[seed],
        ),
    )
}

/// The failed check when every closure (vertices, triangles, seed) stops short of the `needed`
/// vertices: the closures, largest first, are the witness.
fn closures_fall_short(mut closures: Vec<(usize, usize, [u32; 3])>, needed: usize) -> Check {
    closures.sort_by_key(|c| std::cmp::Reverse(c.0));
    let comps: Vec<SeedClosure> = closures
        .iter()
        .take(LIST_LIMIT)
        .map(|&(vertices, triangles, first)| SeedClosure {
            first,
            triangles,
            vertices,
        })
        .collect();
    fails(
        witness::SequentialTriangles::Failure(SequentialFailure::Components(Components {
            components: Some(comps),
            count: closures.len(),
            unreached_triangles: None,
            vertices: Some(needed),
        })),
        format!(
            "no order of Γ's triangles builds it: from every seed the closure stops short (the largest reaches {} of \
             {needed} vertices; {} maximal closures)",
            closures[0].0,
            closures.len()
        ),
    )
}

/// `boundary_adjacency` (Def. 4.2(ii)): every interior vertex adjacent to a boundary vertex is
/// adjacent to a second one, by an edge not collinear with the first.
///
/// Certificate: the number of interior vertices next to the boundary, and for each (in full up
/// to [`CERTIFICATE_LIMIT`]) a pair of non-collinear boundary edges. Witness: the interior
/// vertices with a single boundary neighbour, or whose boundary edges are all collinear (exact
/// orientation test), with those neighbours.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(5, 4, 0.5, 0.0, 0, 1e4)?;
/// let built = granet::Built::new(&scene)?;
/// assert_eq!(granet::unstable::checks::regular::boundary_adjacency(&built).holds, Some(true));
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// `O(E)`.
pub fn boundary_adjacency(built: &Built) -> Check {
    let graph = &built.graph;
    let centres = &built.packing.centres;
    let b = &built.boundary;
    let mut bad = Vec::new();
    let mut bad_count = 0;
    let mut pairs = Vec::new();
    let mut adjacent = 0;
    for &i in &b.interior {
        let mut first: Option<(usize, usize)> = None;
        let mut pair = None;
        let mut neighbours = Vec::new();
        for &(j, e) in graph.incident(i) {
            if !b.is_boundary(j) {
                continue;
            }
            neighbours.push(j);
            match first {
                None => first = Some((j, e)),
                Some((k, f)) => {
                    if pair.is_none() && orient2d(&centres[k], &centres[i], &centres[j]) != 0 {
                        pair = Some([f, e]);
                    }
                }
            }
        }
        if first.is_none() {
            continue;
        }
        adjacent += 1;
        match pair {
            Some(p) => {
                if pairs.len() < CERTIFICATE_LIMIT {
                    pairs.push(VertexEdges {
                        edges: [graph.edges()[p[0]], graph.edges()[p[1]]],
                        vertex: i,
                    });
                }
            }
            None => {
                bad_count += 1;
                if bad.len() < LIST_LIMIT {
                    bad.push(LoneBoundaryContact {
                        reason: if neighbours.len() == 1 {
                            LoneReason::Single
                        } else {
                            LoneReason::Collinear
                        },
                        boundary_neighbours: neighbours,
                        vertex: i,
                    });
                }
            }
        }
    }
    if bad_count > 0 {
        let first = bad[0].vertex;
        return fails(
            witness::BoundaryAdjacency::Failure {
                count: bad_count,
                vertices: bad,
            },
            format!(
                "{bad_count} interior vertex(es) touch the boundary by a single edge or by collinear edges only \
                 (first: {first})"
            ),
        );
    }
    let cert = witness::BoundaryAdjacency::Pairs {
        adjacent_to_boundary: adjacent,
        pairs: (adjacent <= CERTIFICATE_LIMIT).then_some(pairs),
    };
    holds(
        cert,
        format!(
            "each of the {adjacent} interior vertices next to the boundary has two non-collinear boundary edges \
             (exact orientation test)"
        ),
    )
}

/// `anchored`: the greedy Γ_max of the proof of Prop. 4.3 places every interior vertex.
///
/// Start from the boundary vertices; repeatedly place an interior vertex joined to the placed
/// set by two non-collinear edges (exact orientation test). A queue processes each placement
/// once: every unplaced vertex remembers its first placed neighbour, and becomes placeable when
/// a later placed neighbour is not collinear with that one (collinear edges at a vertex lie on
/// one line, so comparing with the first suffices). The result does not depend on the order.
/// When every interior vertex is placed, the `2n` chosen edges give a square block-triangular
/// submatrix of `R` with invertible 2 × 2 diagonal blocks: `rank R = 2n` is proved.
///
/// Certificate: the placement order, each vertex with its two anchoring edges (in full up to
/// [`CERTIFICATE_LIMIT`]). Witness: the unplaced interior vertices.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(5, 4, 0.5, 0.0, 0, 1e4)?;
/// let built = granet::Built::new(&scene)?;
/// assert_eq!(granet::unstable::checks::regular::anchored(&built).holds, Some(true));
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// `O(E)`: each placement scans its incident edges once.
pub fn anchored(built: &Built) -> Check {
    let graph = &built.graph;
    let centres = &built.packing.centres;
    let b = &built.boundary;
    let n = built.packing.len();
    let mut placed: Vec<bool> = (0..n).map(|i| b.is_boundary(i)).collect();
    let mut queued = placed.clone();
    let mut first: Vec<Option<(u32, u32)>> = vec![None; n];
    let mut order: Vec<[usize; 3]> = Vec::with_capacity(b.interior.len());
    let mut queue: VecDeque<usize> = (0..n).filter(|&i| placed[i]).collect();
    let mut anchors: Vec<Option<[u32; 2]>> = vec![None; n];
    while let Some(v) = queue.pop_front() {
        placed[v] = true;
        if let Some([e1, e2]) = anchors[v] {
            order.push([v, e1 as usize, e2 as usize]);
        }
        for &(w, e) in graph.incident(v) {
            if queued[w] {
                continue;
            }
            match first[w] {
                None => first[w] = Some((v as u32, e as u32)),
                Some((a, ea)) => {
                    if orient2d(&centres[a as usize], &centres[w], &centres[v]) != 0 {
                        queued[w] = true;
                        anchors[w] = Some([ea, e as u32]);
                        queue.push_back(w);
                    }
                }
            }
        }
    }
    let unplaced: Vec<usize> = b.interior.iter().copied().filter(|&i| !placed[i]).collect();
    if !unplaced.is_empty() {
        return fails(
            witness::Anchored::Stopped {
                count: unplaced.len(),
                placed: order.len(),
                unplaced: list(&unplaced, CERTIFICATE_LIMIT),
            },
            format!(
                "Γ_max stops after placing {} of {} interior vertices: {} remain, none joined to the placed set by \
                 two non-collinear edges (first: {})",
                order.len(),
                b.interior.len(),
                unplaced.len(),
                unplaced[0]
            ),
        );
    }
    let cert = witness::Anchored::Placed {
        order: (order.len() <= CERTIFICATE_LIMIT).then(|| {
            order
                .iter()
                .map(|&[vertex, e1, e2]| VertexEdges {
                    edges: [graph.edges()[e1], graph.edges()[e2]],
                    vertex,
                })
                .collect()
        }),
        placed: order.len(),
    };
    holds(
        cert,
        format!(
            "Γ_max places all {} interior vertices, each by two non-collinear edges to vertices placed before: the \
             chosen 2n rows of R are block-triangular with invertible blocks, so rank R = 2n",
            order.len()
        ),
    )
}

/// `cell_connected` (Def. 4.1, read as the proof of Prop. 4.3 uses it; docs/model.md): for every set
/// `X` of at least two interior vertices inducing a connected subgraph, two adjacent triangles
/// of Γ have exactly two of their four vertices in `X` (the other two may be boundary vertices).
///
/// The decision is exact, by a search over the candidate violating sets `X` with constraint
/// propagation. Each interior edge with its two triangles is a quad `Q` of four vertices, and a
/// violating `X` must satisfy `|Q ∩ X| != 2` for every quad. For each seed `s` (the smallest
/// vertex of `X`; smaller ones are out) the search grows `X` from `s`, branching on an
/// undecided neighbour of `X` (out, then in); after each decision every quad with one undecided
/// vertex left forces it (two in: it must be in; one in: it must be out) and a fully decided quad
/// with two in refutes the branch. A branch ends when no undecided vertex touches `X`: if `X` is
/// connected and every quad meets it in 0, 1, 3 or 4 vertices, `X` is a violating set.
///
/// The seeds share one trail (below it, the vertices before the seed are out), so a seed costs
/// only its own search.
///
/// Cost: exponential in the worst case. It runs only on triangulations with at most `limit`
/// interior vertices (the pipeline uses [`CELL_EXACT_LIMIT`] = 10⁶) and stops after
/// [`CELL_NODE_BUDGET`] = 10⁷ search nodes; beyond either it answers `null` with the reason. In
/// practice the propagation refutes almost every branch at once (an interior vertex of `X` must
/// see its outside neighbours as isolated gaps in its ring): on hex lattices and jittered hex
/// packings it takes one node per interior vertex, about 1 s for 10⁶ interior vertices
/// (release build).
///
/// Witness: a violating set `X` (sorted). Certificate: the number of sets the search visited.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(5, 5, 0.5, 0.0, 0, 1e4)?;
/// let built = granet::Built::new(&scene)?;
/// let emb = granet::unstable::checks::planar::Embedding::new(&built.packing.centres, &built.graph);
/// let check = granet::unstable::checks::regular::cell_connected(&built, &emb, 100);
/// assert_eq!(check.holds, Some(true));
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// Exponential in the worst case (see above), at most [`CELL_NODE_BUDGET`] nodes; `O(E)` set-up.
pub fn cell_connected(built: &Built, emb: &Embedding, limit: usize) -> Check {
    if !emb.is_triangulation() {
        return undecided(
            "cell connectivity is defined on a triangulation, and Γ is not one (see `triangulation`)".into(),
        );
    }
    let b = &built.boundary;
    let n_int = b.interior.len();
    if n_int < 2 {
        return holds(
            witness::CellConnected::Searched {
                interior: n_int,
                quads: None,
                search_nodes: 0,
            },
            "fewer than two interior vertices: there is no set X to connect".into(),
        );
    }
    if n_int > limit {
        return undecided(format!(
            "the exact search runs on at most {limit} interior vertices; Γ has {n_int} (the greedy `anchored` check \
             is the linear-time certificate that the proof of Prop. 4.3 needs)"
        ));
    }
    let mut search = CellSearch::new(built, emb);
    match search.run() {
        Ok(None) => holds(
            witness::CellConnected::Searched {
                interior: n_int,
                quads: Some(search.quads.len()),
                search_nodes: search.nodes,
            },
            format!(
                "exact search ({} nodes): every connected set of at least two interior vertices has two adjacent \
                 triangles with exactly two of their vertices in it",
                search.nodes
            ),
        ),
        Ok(Some(x)) => {
            let ids: Vec<usize> = x.iter().map(|&v| b.interior[v as usize]).collect();
            fails(
                witness::CellConnected::Violation {
                    x: list(&ids, CERTIFICATE_LIMIT),
                    size: ids.len(),
                },
                format!(
                    "the connected set X of {} interior vertices (first {:?}) meets every pair of adjacent triangles \
                     in 0, 1, 3 or 4 vertices: no cell connects it to the rest",
                    ids.len(),
                    &ids[..ids.len().min(5)]
                ),
            )
        }
        Err(()) => undecided(format!(
            "the exact search stopped after {CELL_NODE_BUDGET} nodes without deciding ({n_int} interior vertices)"
        )),
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Val {
    Und,
    In,
    Out,
}

const NO_VAR: u32 = u32::MAX;

struct CellSearch {
    /// Interior neighbours of each variable (interior vertex), as variables.
    adj: Vec<Vec<u32>>,
    /// Quads as variables (`NO_VAR` for boundary vertices, which are never in X).
    quads: Vec<[u32; 4]>,
    quads_of: Vec<Vec<u32>>,
    cnt_in: Vec<u8>,
    cnt_und: Vec<u8>,
    state: Vec<Val>,
    trail: Vec<u32>,
    ins: Vec<u32>,
    queue: Vec<(u32, Val)>,
    nodes: u64,
    seen: Vec<u64>,
    generation: u64,
}

impl CellSearch {
    fn new(built: &Built, emb: &Embedding) -> Self {
        let b = &built.boundary;
        let graph = &built.graph;
        let n = b.interior.len();
        let var = |v: usize| b.column[v].map_or(NO_VAR, |k| k as u32);
        let adj = b
            .interior
            .iter()
            .map(|&v| {
                graph
                    .incident(v)
                    .iter()
                    .map(|&(w, _)| var(w))
                    .filter(|&w| w != NO_VAR)
                    .collect()
            })
            .collect();
        let mut quads = Vec::new();
        let mut quads_of = vec![Vec::new(); n];
        for (e, c, d) in emb.interior_edges() {
            let [i, j] = graph.edges()[e];
            let q = [var(i), var(j), var(c), var(d)];
            if q.iter().all(|&x| x == NO_VAR) {
                continue;
            }
            for &x in &q {
                if x != NO_VAR {
                    quads_of[x as usize].push(quads.len() as u32);
                }
            }
            quads.push(q);
        }
        let m = quads.len();
        CellSearch {
            adj,
            quads,
            quads_of,
            cnt_in: vec![0; m],
            cnt_und: vec![0; m],
            state: vec![Val::Und; n],
            trail: Vec::new(),
            ins: Vec::new(),
            queue: Vec::new(),
            nodes: 0,
            seen: vec![0; n],
            generation: 0,
        }
    }

    fn run(&mut self) -> Result<Option<Vec<u32>>, ()> {
        let n = self.state.len();
        for (q, quad) in self.quads.iter().enumerate() {
            self.cnt_in[q] = 0;
            self.cnt_und[q] = quad.iter().filter(|&&x| x != NO_VAR).count() as u8;
        }
        // Seeds in order on one trail: below the mark, every vertex before the seed is out (with
        // nothing in, that forces nothing), so each seed costs only its own search.
        for s in 0..n as u32 {
            let mark = self.trail.len();
            self.queue.push((s, Val::In));
            if self.propagate() {
                if let Some(x) = self.search(0)? {
                    return Ok(Some(x));
                }
            }
            self.undo(mark);
            self.queue.clear();
            self.assign(s, Val::Out);
            self.queue.clear();
        }
        Ok(None)
    }

    fn assign(&mut self, v: u32, val: Val) -> bool {
        self.state[v as usize] = val;
        self.trail.push(v);
        if val == Val::In {
            self.ins.push(v);
        }
        let mut ok = true;
        for k in 0..self.quads_of[v as usize].len() {
            let q = self.quads_of[v as usize][k] as usize;
            self.cnt_und[q] -= 1;
            if val == Val::In {
                self.cnt_in[q] += 1;
            }
            match (self.cnt_und[q], self.cnt_in[q]) {
                (0, 2) => ok = false,
                (1, c @ (1 | 2)) => {
                    let u = self.quads[q]
                        .iter()
                        .copied()
                        .find(|&x| x != NO_VAR && self.state[x as usize] == Val::Und)
                        .expect("one undecided vertex");
                    self.queue
                        .push((u, if c == 2 { Val::In } else { Val::Out }));
                }
                _ => {}
            }
        }
        ok
    }

    fn propagate(&mut self) -> bool {
        while let Some((u, val)) = self.queue.pop() {
            let consistent = match self.state[u as usize] {
                Val::Und => self.assign(u, val),
                s => s == val,
            };
            if !consistent {
                self.queue.clear();
                return false;
            }
        }
        true
    }

    fn undo(&mut self, mark: usize) {
        while self.trail.len() > mark {
            let v = self.trail.pop().expect("above the mark");
            let val = self.state[v as usize];
            if val == Val::In {
                self.ins.pop();
            }
            for &q in &self.quads_of[v as usize] {
                self.cnt_und[q as usize] += 1;
                if val == Val::In {
                    self.cnt_in[q as usize] -= 1;
                }
            }
            self.state[v as usize] = Val::Und;
        }
    }

    fn search(&mut self, ptr: usize) -> Result<Option<Vec<u32>>, ()> {
        self.nodes += 1;
        if self.nodes > CELL_NODE_BUDGET {
            return Err(());
        }
        let mut p = ptr;
        let mut branch = None;
        while p < self.ins.len() {
            let x = self.ins[p] as usize;
            if let Some(&w) = self.adj[x]
                .iter()
                .find(|&&w| self.state[w as usize] == Val::Und)
            {
                branch = Some(w);
                break;
            }
            p += 1;
        }
        let Some(w) = branch else {
            return Ok(self.violating().then(|| {
                let mut x = self.ins.clone();
                x.sort_unstable();
                x
            }));
        };
        for val in [Val::Out, Val::In] {
            let mark = self.trail.len();
            self.queue.push((w, val));
            if self.propagate() {
                if let Some(x) = self.search(p)? {
                    return Ok(Some(x));
                }
            }
            self.undo(mark);
        }
        Ok(None)
    }

    /// Whether the current In set, with everything undecided out, is a violating X.
    fn violating(&mut self) -> bool {
        if self.ins.len() < 2 {
            return false;
        }
        // Connected? (stamps instead of a fresh array: leaves are many on big graphs)
        self.generation += 1;
        let g = self.generation;
        let mut stack = vec![self.ins[0]];
        self.seen[self.ins[0] as usize] = g;
        let mut reached = 1;
        while let Some(v) = stack.pop() {
            for &w in &self.adj[v as usize] {
                if self.state[w as usize] == Val::In && self.seen[w as usize] != g {
                    self.seen[w as usize] = g;
                    reached += 1;
                    stack.push(w);
                }
            }
        }
        if reached != self.ins.len() {
            return false;
        }
        self.ins.iter().all(|&x| {
            self.quads_of[x as usize].iter().all(|&q| {
                self.quads[q as usize]
                    .iter()
                    .filter(|&&v| v != NO_VAR && self.state[v as usize] == Val::In)
                    .count()
                    != 2
            })
        })
    }
}
