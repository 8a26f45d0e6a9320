//! Planarity checks: is Γ a triangulation of a convex polygon, and is it the Delaunay
//! triangulation of the centres.
//!
//! Both rest on one [`Embedding`]: the rotation system of Γ (neighbours of each vertex sorted
//! counter-clockwise with exact predicates) and its faces. Everything geometric is decided with
//! the exact predicates of [`super::predicates`].

use std::collections::HashSet;

use nalgebra::Point2;
use spade::handles::FixedVertexHandle;
use spade::{
    ConstrainedDelaunayTriangulation, DelaunayTriangulation, Intersection,
    LineIntersectionIterator, Triangulation,
};

use super::geometry::for_close_pairs;
use super::predicates::{incircle, orient2d};
use super::witness::{self, DelaunayComparison, NotLocallyDelaunayEdge};
use super::{fails, holds, list, undecided, CERTIFICATE_LIMIT, LIST_LIMIT};
use crate::checks::Check;
use crate::model::build::Built;
use crate::model::graph::ContactGraph;

const NONE: u32 = u32::MAX;

/// Why Γ is not a triangulation of a convex polygon with the boundary on its outer face: the
/// witness of the `triangulation` check, its `kind` the variant's name in the JSON.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Defect {
    /// Fewer than three vertices or edges, or the centres and the graph disagree in size.
    TooSmall {
        /// Vertices.
        vertices: usize,
        /// Edges.
        edges: usize,
    },
    /// Two edges leave `vertex` in the same direction (they overlap).
    #[serde(rename = "overlapping_edges")]
    Overlap {
        /// The common end.
        vertex: usize,
        /// The two overlapping edges `[i, j]`.
        edges: [[usize; 2]; 2],
    },
    /// Γ is not connected (isolated vertices included).
    Disconnected {
        /// Number of connected components.
        components: usize,
        /// Some vertices outside the component of vertex 0.
        #[serde(rename = "vertices")]
        outside: Vec<usize>,
    },
    /// Two edges cross.
    Crossing {
        /// The two edges `[i, j]`.
        edges: [[usize; 2]; 2],
    },
    /// An edge passes through the centre of a third particle.
    #[serde(rename = "edge_through_centre")]
    ThroughVertex {
        /// The edge `[i, j]`.
        edge: [usize; 2],
    },
    /// Bounded faces that are not counter-clockwise triangles (holes, polygons).
    NonTriangularFaces {
        /// The faces as vertex cycles (at most [`LIST_LIMIT`]).
        faces: Vec<Vec<usize>>,
        /// How many there are.
        count: usize,
    },
    /// The outer boundary visits a vertex twice (two pieces joined at one vertex).
    #[serde(rename = "pinched_boundary")]
    Pinched {
        /// The vertex.
        vertex: usize,
    },
    /// A reflex (or backtracking) corner of the outer boundary: the domain is not convex.
    #[serde(rename = "reflex_boundary_vertex")]
    Reflex {
        /// The corner.
        vertex: usize,
        /// Its neighbours on the boundary, counter-clockwise before and after.
        neighbours: [usize; 2],
    },
    /// The outer boundary winds around more than once.
    #[serde(rename = "boundary_winds")]
    Winding {
        /// Its turning number.
        turns: usize,
    },
    /// Γ triangulates a convex polygon, but boundary particles lie inside it.
    BoundaryInside {
        /// How many.
        count: usize,
        /// The first ones.
        particles: Vec<usize>,
    },
}

impl Defect {
    /// One sentence for the `detail` of the check.
    pub fn describe(&self) -> String {
        match self {
            Defect::TooSmall { vertices, edges } => {
                format!("{vertices} vertices and {edges} edges cannot triangulate a polygon")
            }
            Defect::Overlap { vertex, edges } => format!(
                "edges {:?} and {:?} leave vertex {vertex} in the same direction and overlap",
                edges[0], edges[1]
            ),
            Defect::Disconnected { components, .. } => {
                format!("Γ has {components} connected components")
            }
            Defect::Crossing { edges } => {
                format!("edges {:?} and {:?} cross", edges[0], edges[1])
            }
            Defect::ThroughVertex { edge } => {
                format!("edge {edge:?} passes through the centre of another particle")
            }
            Defect::NonTriangularFaces { count, .. } => {
                format!("{count} bounded face(s) of Γ are not triangles (holes or polygons)")
            }
            Defect::Pinched { vertex } => format!(
                "the outer boundary passes twice through vertex {vertex}: Ω is not a polygon"
            ),
            Defect::Reflex { vertex, .. } => format!(
                "the outer boundary has a reflex corner at vertex {vertex}: Ω is not convex"
            ),
            Defect::Winding { turns } => {
                format!("the outer boundary winds {turns} times around Ω")
            }
            Defect::BoundaryInside { count, particles } => format!(
                "{count} boundary particle(s) lie inside Γ, not on its outer face (first: {})",
                particles[0]
            ),
        }
    }
}

/// The rotation system of Γ and, when Γ is a triangulation of a convex polygon, its triangles.
///
/// Half-edges are the slots of the adjacency lists: slot `s` of vertex `i` is the directed edge
/// `i → nbr(s)`; slots of a vertex are sorted counter-clockwise by direction. The face of a
/// half-edge is the one on its left; bounded faces run counter-clockwise.
#[derive(Debug, Clone)]
pub struct Embedding {
    offsets: Vec<usize>,
    nbr: Vec<u32>,
    edge: Vec<u32>,
    twin: Vec<u32>,
    face: Vec<u32>,
    triangles: Vec<[u32; 3]>,
    outer: Vec<u32>,
    defect: Option<Defect>,
}

impl Embedding {
    /// Sorts every vertex's neighbours by angle, traces the faces, and decides whether Γ is a
    /// triangulation of a convex polygon.
    ///
    /// The test is exact and needs no search for crossings in the positive case: if every
    /// bounded face of the angular rotation system is a counter-clockwise triangle, Euler's
    /// formula holds, and the outer face is a simple convex polygon of turning number one, the
    /// piecewise-linear map from the abstract disk is locally injective and maps its boundary
    /// once around a convex polygon, hence is an embedding covering the polygon exactly once.
    /// Only when that fails are crossings looked for (a constrained Delaunay triangulation with
    /// Γ's edges as constraints), to name the best witness.
    ///
    /// # Examples
    /// ```
    /// use nalgebra::Point2;
    /// use granet::unstable::checks::planar::Embedding;
    /// use granet::unstable::graph::ContactGraph;
    /// let centres = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(0.0, 1.0)];
    /// let graph = ContactGraph::from_edges(3, [[0, 1], [1, 2], [0, 2]]);
    /// let emb = Embedding::new(&centres, &graph);
    /// assert!(emb.is_triangulation());
    /// assert_eq!(emb.triangles().len(), 1);
    /// ```
    ///
    /// # Runtime
    /// `O(E log Δ)` (Δ the largest degree) for the angular sort, `O(E)` for the faces;
    /// `O((N + E) log N)` more on failure to look for a crossing pair.
    pub fn new(centres: &[Point2<f64>], graph: &ContactGraph) -> Self {
        let n = graph.vertex_count();
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        for i in 0..n {
            offsets.push(offsets[i] + graph.incident(i).len());
        }
        let h = offsets[n];
        let mut emb = Embedding {
            offsets,
            nbr: Vec::with_capacity(h),
            edge: Vec::with_capacity(h),
            twin: vec![NONE; h],
            face: vec![NONE; h],
            triangles: Vec::new(),
            outer: Vec::new(),
            defect: None,
        };
        if centres.len() != n || n < 3 || graph.edge_count() < 3 {
            emb.defect = Some(Defect::TooSmall {
                vertices: n,
                edges: graph.edge_count(),
            });
            return emb;
        }
        emb.defect = emb.build(centres, graph);
        if emb.defect.is_some() {
            emb.triangles.clear();
            emb.outer.clear();
            emb.face.iter_mut().for_each(|f| *f = NONE);
        }
        emb
    }

    fn build(&mut self, centres: &[Point2<f64>], graph: &ContactGraph) -> Option<Defect> {
        let n = graph.vertex_count();
        let mut overlap = None;
        let mut items: Vec<(u32, u32)> = Vec::new();
        for i in 0..n {
            items.clear();
            items.extend(graph.incident(i).iter().map(|&(j, e)| (j as u32, e as u32)));
            let o = &centres[i];
            items.sort_by(|a, b| angle_cmp(o, &centres[a.0 as usize], &centres[b.0 as usize]));
            for w in items.windows(2) {
                let same = angle_cmp(o, &centres[w[0].0 as usize], &centres[w[1].0 as usize])
                    == std::cmp::Ordering::Equal;
                if same && overlap.is_none() {
                    let edges = graph.edges();
                    overlap = Some(Defect::Overlap {
                        vertex: i,
                        edges: [edges[w[0].1 as usize], edges[w[1].1 as usize]],
                    });
                }
            }
            self.nbr.extend(items.iter().map(|x| x.0));
            self.edge.extend(items.iter().map(|x| x.1));
        }
        if overlap.is_some() {
            return overlap;
        }
        // Twins: the two slots of every edge.
        let mut slots = vec![[NONE; 2]; graph.edge_count()];
        for i in 0..n {
            for s in self.offsets[i]..self.offsets[i + 1] {
                let side = usize::from(i > self.nbr[s] as usize);
                slots[self.edge[s] as usize][side] = s as u32;
            }
        }
        for pair in &slots {
            self.twin[pair[0] as usize] = pair[1];
            self.twin[pair[1] as usize] = pair[0];
        }
        if let Some(d) = disconnected(graph) {
            return Some(d);
        }
        // Faces.
        let mut face_start: Vec<u32> = Vec::new();
        let mut face_len: Vec<u32> = Vec::new();
        let mut face_id = vec![NONE; self.nbr.len()];
        for s0 in 0..self.nbr.len() {
            if face_id[s0] != NONE {
                continue;
            }
            let f = face_start.len() as u32;
            let mut s = s0;
            let mut len = 0u32;
            while face_id[s] == NONE {
                face_id[s] = f;
                len += 1;
                s = self.next(s);
            }
            face_start.push(s0 as u32);
            face_len.push(len);
        }
        let faces = face_start.len();
        let mut bad: Vec<usize> = Vec::new();
        let mut tri_of_face = vec![NONE; faces];
        for f in 0..faces {
            let s = face_start[f] as usize;
            if face_len[f] == 3 {
                let a = self.tail(s);
                let b = self.nbr[s] as usize;
                let c = self.nbr[self.next(s)] as usize;
                if orient2d(&centres[a], &centres[b], &centres[c]) > 0 {
                    tri_of_face[f] = self.triangles.len() as u32;
                    self.triangles.push([a as u32, b as u32, c as u32]);
                    continue;
                }
            }
            bad.push(f);
        }
        let euler = n as i64 - graph.edge_count() as i64 + faces as i64;
        if euler != 2 || bad.len() != 1 {
            if let Some(d) = find_crossing(centres, graph) {
                return Some(d);
            }
            // The outer face is the most clockwise of the bad ones; list the others.
            let area = |f: usize| {
                let c = self.cycle(face_start[f] as usize);
                let m = c.len();
                (0..m)
                    .map(|k| {
                        let (p, q) = (&centres[c[k]], &centres[c[(k + 1) % m]]);
                        p.x * q.y - p.y * q.x
                    })
                    .sum::<f64>()
            };
            let outer = bad
                .iter()
                .copied()
                .min_by(|&f, &g| area(f).total_cmp(&area(g)));
            let others: Vec<usize> = bad.iter().copied().filter(|&f| Some(f) != outer).collect();
            let count = others.len();
            let faces = others
                .iter()
                .take(LIST_LIMIT)
                .map(|&f| self.cycle(face_start[f] as usize))
                .collect();
            return Some(Defect::NonTriangularFaces { faces, count });
        }
        // The outer face, traced clockwise; reversed it runs counter-clockwise.
        let mut outer = self.cycle(face_start[bad[0]] as usize);
        outer.reverse();
        let defect = outer_defect(centres, &outer);
        if defect.is_some() {
            return find_crossing(centres, graph).or(defect);
        }
        for (s, f) in face_id.iter().enumerate() {
            self.face[s] = tri_of_face[*f as usize];
        }
        self.outer = outer.into_iter().map(|v| v as u32).collect();
        None
    }

    fn tail(&self, s: usize) -> usize {
        // Slots are grouped by vertex: find the vertex owning slot `s`.
        self.offsets.partition_point(|&o| o <= s) - 1
    }

    /// The next half-edge of the face left of half-edge `s`.
    fn next(&self, s: usize) -> usize {
        let t = self.twin[s] as usize;
        let v = self.nbr[s] as usize;
        let (lo, hi) = (self.offsets[v], self.offsets[v + 1]);
        if t == lo {
            hi - 1
        } else {
            t - 1
        }
    }

    fn cycle(&self, start: usize) -> Vec<usize> {
        let mut out = vec![self.tail(start)];
        let mut s = start;
        loop {
            let head = self.nbr[s] as usize;
            s = self.next(s);
            if s == start {
                return out;
            }
            out.push(head);
        }
    }

    /// Whether Γ is a triangulation of a convex polygon.
    pub fn is_triangulation(&self) -> bool {
        self.defect.is_none()
    }

    /// Why it is not, if it is not.
    pub fn defect(&self) -> Option<&Defect> {
        self.defect.as_ref()
    }

    /// The bounded faces, counter-clockwise (empty unless [`Self::is_triangulation`]).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The outer boundary, counter-clockwise (empty unless [`Self::is_triangulation`]).
    pub fn outer_cycle(&self) -> &[u32] {
        &self.outer
    }

    /// For edge `e = [i, j]`: the triangles left of `i → j` and left of `j → i` (`None`: the
    /// outer face), or `None` when Γ is not a triangulation.
    pub fn edge_faces(&self, graph: &ContactGraph, e: usize) -> Option<[Option<usize>; 2]> {
        if !self.is_triangulation() {
            return None;
        }
        let [i, j] = graph.edges()[e];
        let s = self.slot(i, j)?;
        let t = self.twin[s] as usize;
        let f = |x: u32| (x != NONE).then_some(x as usize);
        Some([f(self.face[s]), f(self.face[t])])
    }

    fn slot(&self, i: usize, j: usize) -> Option<usize> {
        (self.offsets[i]..self.offsets[i + 1]).find(|&s| self.nbr[s] as usize == j)
    }

    /// The interior edges with their two opposite vertices: `(e, c, d)` with `c` left of
    /// `i → j` and `d` right of it (empty unless [`Self::is_triangulation`]).
    pub fn interior_edges(&self) -> Vec<(usize, usize, usize)> {
        if !self.is_triangulation() {
            return Vec::new();
        }
        let mut out = Vec::with_capacity(self.nbr.len() / 2);
        for (i, w) in self.offsets.windows(2).enumerate() {
            for s in w[0]..w[1] {
                let j = self.nbr[s] as usize;
                if i > j {
                    continue;
                }
                let t = self.twin[s] as usize;
                let (f, g) = (self.face[s], self.face[t]);
                if f == NONE || g == NONE {
                    continue;
                }
                let c = self.apex(f as usize, i, j);
                let d = self.apex(g as usize, i, j);
                out.push((self.edge[s] as usize, c, d));
            }
        }
        out
    }

    /// The interior edges with the triangles on their two sides: `(e, left, right)` with `left`
    /// the triangle left of `i → j` (empty unless [`Self::is_triangulation`]).
    pub fn dual_edges(&self) -> Vec<(usize, usize, usize)> {
        if !self.is_triangulation() {
            return Vec::new();
        }
        let mut out = Vec::with_capacity(self.nbr.len() / 2);
        for (i, w) in self.offsets.windows(2).enumerate() {
            for s in w[0]..w[1] {
                if i > self.nbr[s] as usize {
                    continue;
                }
                let (f, g) = (self.face[s], self.face[self.twin[s] as usize]);
                if f != NONE && g != NONE {
                    out.push((self.edge[s] as usize, f as usize, g as usize));
                }
            }
        }
        out
    }

    fn apex(&self, t: usize, i: usize, j: usize) -> usize {
        self.triangles[t]
            .iter()
            .map(|&v| v as usize)
            .find(|&v| v != i && v != j)
            .expect("a triangle has a third vertex")
    }
}

/// Orders directions from `o` counter-clockwise starting at the positive x axis; `Equal` only
/// for the same direction.
fn angle_cmp(o: &Point2<f64>, p: &Point2<f64>, q: &Point2<f64>) -> std::cmp::Ordering {
    let half = |p: &Point2<f64>| u8::from(!(p.y > o.y || (p.y == o.y && p.x > o.x)));
    half(p)
        .cmp(&half(q))
        .then_with(|| 0.cmp(&orient2d(o, p, q)))
}

fn disconnected(graph: &ContactGraph) -> Option<Defect> {
    let n = graph.vertex_count();
    let mut label = vec![usize::MAX; n];
    let mut components = 0;
    let mut stack = Vec::new();
    for s in 0..n {
        if label[s] != usize::MAX {
            continue;
        }
        label[s] = components;
        stack.push(s);
        while let Some(v) = stack.pop() {
            for &(w, _) in graph.incident(v) {
                if label[w] == usize::MAX {
                    label[w] = components;
                    stack.push(w);
                }
            }
        }
        components += 1;
    }
    (components > 1).then(|| Defect::Disconnected {
        components,
        outside: (0..n).filter(|&v| label[v] != 0).take(LIST_LIMIT).collect(),
    })
}

/// Convexity, simplicity and turning number of the counter-clockwise outer cycle.
fn outer_defect(centres: &[Point2<f64>], outer: &[usize]) -> Option<Defect> {
    let m = outer.len();
    let mut seen = HashSet::with_capacity(m);
    for &v in outer {
        if !seen.insert(v) {
            return Some(Defect::Pinched { vertex: v });
        }
    }
    let upper = |a: &Point2<f64>, b: &Point2<f64>| b.y > a.y || (b.y == a.y && b.x > a.x);
    let mut turns = 0;
    for k in 0..m {
        let (p, v, q) = (outer[(k + m - 1) % m], outer[k], outer[(k + 1) % m]);
        let (cp, cv, cq) = (&centres[p], &centres[v], &centres[q]);
        let o = orient2d(cp, cv, cq);
        let backtrack = o == 0 && {
            // Collinear: p and q on the same side of v means the boundary turns back.
            let side = |a: &Point2<f64>| (a.x.total_cmp(&cv.x), a.y.total_cmp(&cv.y));
            side(cp) == side(cq)
        };
        if o < 0 || backtrack {
            return Some(Defect::Reflex {
                vertex: v,
                neighbours: [p, q],
            });
        }
        if !upper(cp, cv) && upper(cv, cq) {
            turns += 1;
        }
    }
    (turns != 1).then_some(Defect::Winding { turns })
}

/// Looks for two crossing edges, or an edge through a centre, with spade's constrained
/// triangulation (exact predicates).
fn find_crossing(centres: &[Point2<f64>], graph: &ContactGraph) -> Option<Defect> {
    let points: Vec<_> = centres
        .iter()
        .map(|p| spade::Point2::new(p.x, p.y))
        .collect();
    let edges = graph.edges().to_vec();
    let mut conflicts = Vec::new();
    let cdt = ConstrainedDelaunayTriangulation::<spade::Point2<f64>>::try_bulk_load_cdt(
        points,
        edges.clone(),
        |e| conflicts.push(e),
    )
    .ok()?;
    let handle = FixedVertexHandle::from_index;
    if let Some(&[a, b]) = conflicts.first() {
        let first = [a.min(b), a.max(b)];
        let other = cdt
            .get_conflicting_edges_between_vertices(handle(a), handle(b))
            .map(|e| {
                let [p, q] = e.vertices();
                let (p, q) = (p.fix().index(), q.fix().index());
                [p.min(q), p.max(q)]
            })
            .find(|o| graph.edge_id(o[0], o[1]).is_some());
        return Some(match other {
            Some(o) => Defect::Crossing { edges: [first, o] },
            None => Defect::ThroughVertex { edge: first },
        });
    }
    if cdt.num_constraints() != edges.len() {
        for &[a, b] in &edges {
            if !cdt.exists_constraint(handle(a), handle(b)) {
                return Some(Defect::ThroughVertex { edge: [a, b] });
            }
        }
    }
    None
}

/// `triangulation`: Γ is a planar straight-line graph whose bounded faces are triangles
/// covering a convex polygon, and every boundary particle lies on its outer face.
///
/// Certificate: the number of triangles and the outer cycle (counter-clockwise, listed when it
/// has at most [`CERTIFICATE_LIMIT`] vertices), with the free particles that lie on it.
/// Witness: the [`Defect`] (a crossing pair, an edge through a centre, overlapping edges, a
/// non-triangular face, a reflex or pinched boundary vertex), or the boundary particles that
/// are not on the outer face.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(5, 4, 0.5, 0.0, 0, 1e4)?;
/// let built = granet::Built::new(&scene)?;
/// let emb = granet::unstable::checks::planar::Embedding::new(&built.packing.centres, &built.graph);
/// assert_eq!(granet::unstable::checks::planar::triangulation(&built, &emb).holds, Some(true));
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// That of [`Embedding::new`] plus `O(N)`.
pub fn triangulation(built: &Built, emb: &Embedding) -> Check {
    if let Some(d) = emb.defect() {
        return fails(
            witness::Triangulation::Defect(d.clone()),
            format!(
                "Γ is not a triangulation of a convex polygon: {}",
                d.describe()
            ),
        );
    }
    let n = built.packing.len();
    let mut on_hull = vec![false; n];
    for &v in emb.outer_cycle() {
        on_hull[v as usize] = true;
    }
    let inside: Vec<usize> = (0..n)
        .filter(|&i| built.boundary.is_boundary(i) && !on_hull[i])
        .collect();
    let free_on_hull: Vec<usize> = emb
        .outer_cycle()
        .iter()
        .map(|&v| v as usize)
        .filter(|&v| !built.boundary.is_boundary(v))
        .collect();
    let triangles = emb.triangles().len();
    if !inside.is_empty() {
        return fails(
            witness::Triangulation::Defect(Defect::BoundaryInside {
                count: inside.len(),
                particles: list(&inside, LIST_LIMIT),
            }),
            format!(
                "Γ triangulates a convex polygon ({triangles} triangles), but {} boundary particle(s) lie inside it, \
                 not on the outer face (first: {})",
                inside.len(),
                inside[0]
            ),
        );
    }
    let hull = emb.outer_cycle();
    let cert = witness::ConvexCertificate {
        free_on_hull: list(&free_on_hull, LIST_LIMIT),
        free_on_hull_count: free_on_hull.len(),
        hull: (hull.len() <= CERTIFICATE_LIMIT).then(|| hull.to_vec()),
        hull_length: hull.len(),
        triangles,
    };
    holds(
        witness::Triangulation::Convex(cert),
        format!(
            "Γ triangulates a convex polygon with {triangles} triangles, {} vertices on its outer face (exact \
             predicates); every boundary particle is on the outer face{}",
            hull.len(),
            if free_on_hull.is_empty() {
                String::new()
            } else {
                format!(", and so are {} free particle(s)", free_on_hull.len())
            }
        ),
    )
}

/// `delaunay`: Γ equals the Delaunay graph of the centres, decided with exact predicates.
///
/// When Γ is a triangulation of a convex polygon (see [`Embedding`]), it is a Delaunay
/// triangulation if and only if every interior edge is locally Delaunay (Delaunay's lemma):
/// the vertex opposite across the edge is not strictly inside the circumcircle of the triangle
/// on this side. An edge with its four vertices exactly cocircular is a tie: both diagonals are
/// Delaunay; ties are reported, not counted as failures. Otherwise Γ is compared with spade's
/// Delaunay triangulation: Delaunay edges missing from Γ (ties excepted) and Γ edges that are
/// not Delaunay (a Γ edge is a tie when every Delaunay edge it crosses is a tie).
///
/// With disks of different radii a real contact (`|x_i - x_j| <= (a_i + a_j)(1 + tolerance)`)
/// can be missing from the Delaunay graph; such pairs are listed under `contacts_not_delaunay`
/// and named in the detail (they do not change the verdict, which is about Γ).
///
/// Witness: the edges that are not locally Delaunay with their opposite vertices, or the
/// missing and extra edges.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(5, 4, 0.5, 0.05, 1, 1e4)?;
/// let built = granet::Built::new(&scene)?;
/// let emb = granet::unstable::checks::planar::Embedding::new(&built.packing.centres, &built.graph);
/// assert_eq!(granet::unstable::checks::planar::delaunay(&built, &emb, 1e-6).holds, Some(true));
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// `O(E)` exact in-circle tests for a triangulation, `O(N log N)` (spade) otherwise, plus
/// `O(N)` expected for the touching pairs (a uniform grid).
pub fn delaunay(built: &Built, emb: &Embedding, tolerance: f64) -> Check {
    let centres = &built.packing.centres;
    let graph = &built.graph;
    if emb.is_triangulation() {
        let mut bad = Vec::new();
        let mut ties = Vec::new();
        let mut bad_count = 0;
        for (e, c, d) in emb.interior_edges() {
            let [i, j] = graph.edges()[e];
            match incircle(&centres[i], &centres[j], &centres[c], &centres[d]) {
                1 => {
                    bad_count += 1;
                    if bad.len() < LIST_LIMIT {
                        bad.push(NotLocallyDelaunayEdge {
                            edge: [i, j],
                            opposite: [c, d],
                        });
                    }
                }
                0 => ties.push([i, j]),
                _ => {}
            }
        }
        if bad_count > 0 {
            let first = bad[0].edge;
            return fails(
                witness::Delaunay::Compared(DelaunayComparison::NotLocallyDelaunay {
                    count: bad_count,
                    edges: bad,
                }),
                format!(
                    "{bad_count} edge(s) of Γ are not locally Delaunay: the opposite vertex lies strictly inside \
                     the circumcircle (first: [{},{}]); flipping them gives the Delaunay triangulation",
                    first[0], first[1]
                ),
            );
        }
        let missing = contacts_missing(built, tolerance, |i, j| graph.edge_id(i, j).is_some());
        return holds(
            witness::Delaunay::LocallyDelaunay(witness::LocallyDelaunay {
                contacts_not_delaunay: list(&missing, LIST_LIMIT),
                contacts_not_delaunay_count: missing.len(),
                tie_count: ties.len(),
                ties: list(&ties, LIST_LIMIT),
            }),
            format!(
                "every interior edge of the triangulation Γ is locally Delaunay (exact in-circle tests), so Γ is a \
                 Delaunay triangulation{}{}",
                tie_note(ties.len()),
                missing_note(&missing)
            ),
        );
    }
    compare_with_spade(built, tolerance)
}

fn tie_note(ties: usize) -> String {
    if ties == 0 {
        String::new()
    } else {
        format!("; {ties} cocircular tie(s): there Γ chose one of two equally Delaunay diagonals")
    }
}

fn missing_note(missing: &[[usize; 2]]) -> String {
    if missing.is_empty() {
        String::new()
    } else {
        format!(
            "; note: {} touching or overlapping pair(s) of disks are not Delaunay edges (polydisperse disks: a real \
             contact is missing from the Delaunay graph), first {:?}",
            missing.len(),
            missing[0]
        )
    }
}

/// Touching pairs (`|x_i - x_j| <= (a_i + a_j)(1 + tolerance)`, the `touching` rule) for which
/// `is_delaunay` is false.
fn contacts_missing(
    built: &Built,
    tolerance: f64,
    is_delaunay: impl Fn(usize, usize) -> bool,
) -> Vec<[usize; 2]> {
    let r = &built.packing.radii;
    let factor = 1.0 + tolerance.max(0.0);
    let mut out = Vec::new();
    for_close_pairs(&built.packing.centres, r, factor, |i, j, d| {
        if d <= (r[i] + r[j]) * factor && !is_delaunay(i, j) {
            out.push([i, j]);
        }
    });
    out.sort_unstable();
    out
}

fn compare_with_spade(built: &Built, tolerance: f64) -> Check {
    let centres = &built.packing.centres;
    let graph = &built.graph;
    if centres.len() < 2 {
        return holds(
            witness::Delaunay::Empty(witness::Empty {}),
            "fewer than two particles: the Delaunay graph is empty".into(),
        );
    }
    let spade = match SpadeDelaunay::of(centres) {
        Ok(spade) => spade,
        Err(cannot) => return undecided(cannot),
    };
    let missing = spade.missing_from(graph);
    let (extra, extra_ties) = spade.extra_in(graph);
    let factor = 1.0 + tolerance.max(0.0);
    let r = &built.packing.radii;
    let contact =
        |k: &[usize; 2]| (centres[k[0]] - centres[k[1]]).norm() <= (r[k[0]] + r[k[1]]) * factor;
    let extra_contacts: Vec<[usize; 2]> = extra.iter().copied().filter(|k| contact(k)).collect();
    let not_delaunay = contacts_missing(built, tolerance, |i, j| spade.edges.contains(&[i, j]));
    delaunay_verdict(
        graph,
        &spade,
        Differences {
            missing,
            extra,
            extra_ties,
            extra_contacts,
            not_delaunay,
        },
    )
}

/// spade's Delaunay triangulation of the centres, its edges and the edges whose quadrilateral
/// is cocircular (either diagonal is Delaunay).
struct SpadeDelaunay {
    /// The triangulation.
    dt: DelaunayTriangulation<spade::Point2<f64>>,
    /// Its edges `[low, high]`.
    edges: HashSet<[usize; 2]>,
    /// Its edges whose two triangles are cocircular (exact `incircle`).
    ties: HashSet<[usize; 2]>,
}

impl SpadeDelaunay {
    /// The triangulation of `centres`, or why spade cannot make it.
    fn of(centres: &[Point2<f64>]) -> Result<Self, String> {
        let points: Vec<_> = centres
            .iter()
            .map(|p| spade::Point2::new(p.x, p.y))
            .collect();
        let Ok(dt) = DelaunayTriangulation::<spade::Point2<f64>>::bulk_load_stable(points) else {
            return Err(
                "spade cannot triangulate the centres (coordinates out of its range)".into(),
            );
        };
        let mut edges: HashSet<[usize; 2]> = HashSet::with_capacity(3 * centres.len());
        let mut ties: HashSet<[usize; 2]> = HashSet::new();
        for e in dt.undirected_edges() {
            let d = e.as_directed();
            let (a, b) = (d.from().fix().index(), d.to().fix().index());
            let key = [a.min(b), a.max(b)];
            edges.insert(key);
            if let (Some(c), Some(w)) = (d.opposite_vertex(), d.rev().opposite_vertex()) {
                let (c, w) = (c.fix().index(), w.fix().index());
                if incircle(&centres[a], &centres[b], &centres[c], &centres[w]) == 0 {
                    ties.insert(key);
                }
            }
        }
        Ok(SpadeDelaunay { dt, edges, ties })
    }

    /// The Delaunay edges missing from `graph` that no cocircular tie excuses, sorted.
    fn missing_from(&self, graph: &ContactGraph) -> Vec<[usize; 2]> {
        let mut m: Vec<_> = self
            .edges
            .iter()
            .copied()
            .filter(|k| graph.edge_id(k[0], k[1]).is_none() && !self.ties.contains(k))
            .collect();
        m.sort_unstable();
        m
    }

    /// The edges of `graph` that are not Delaunay, and how many others are Delaunay by a tie.
    fn extra_in(&self, graph: &ContactGraph) -> (Vec<[usize; 2]>, usize) {
        let mut extra = Vec::new();
        let mut extra_ties = 0;
        for &[a, b] in graph.edges() {
            if self.edges.contains(&[a, b]) {
                continue;
            }
            if self.crosses_ties_only(a, b) {
                extra_ties += 1;
            } else {
                extra.push([a, b]);
            }
        }
        (extra, extra_ties)
    }

    /// Whether the segment from `a` to `b` crosses only tie edges and meets no vertex but its
    /// ends: then it is the other diagonal of cocircular points, Delaunay too.
    fn crosses_ties_only(&self, a: usize, b: usize) -> bool {
        for x in LineIntersectionIterator::new_from_handles(
            &self.dt,
            FixedVertexHandle::from_index(a),
            FixedVertexHandle::from_index(b),
        ) {
            let tie = match x {
                Intersection::EdgeIntersection(e) => {
                    let (p, q) = (e.from().fix().index(), e.to().fix().index());
                    self.ties.contains(&[p.min(q), p.max(q)])
                }
                Intersection::VertexIntersection(v) => {
                    let v = v.fix().index();
                    v == a || v == b
                }
                Intersection::EdgeOverlap(_) => false,
            };
            if !tie {
                return false;
            }
        }
        true
    }
}

/// Where Γ and the Delaunay graph differ.
struct Differences {
    /// Delaunay edges missing from Γ.
    missing: Vec<[usize; 2]>,
    /// Edges of Γ that are not Delaunay.
    extra: Vec<[usize; 2]>,
    /// Edges of Γ that are Delaunay by a cocircular tie.
    extra_ties: usize,
    /// The extra edges between touching disks.
    extra_contacts: Vec<[usize; 2]>,
    /// Touching pairs that are not Delaunay edges.
    not_delaunay: Vec<[usize; 2]>,
}

/// The check: holds when Γ has exactly the Delaunay edges, fails with the differences
/// otherwise.
fn delaunay_verdict(graph: &ContactGraph, spade: &SpadeDelaunay, diff: Differences) -> Check {
    let Differences {
        missing,
        extra,
        extra_ties,
        extra_contacts,
        not_delaunay,
    } = diff;
    let dt_count = spade.edges.len();
    let same_size = graph.edge_count() == dt_count;
    let ok = missing.is_empty() && extra.is_empty() && same_size;
    let witness = witness::Delaunay::Compared(DelaunayComparison::DiffersFromDelaunay(
        witness::Differences {
            contacts_not_delaunay: list(&not_delaunay, LIST_LIMIT),
            contacts_not_delaunay_count: not_delaunay.len(),
            delaunay_edges: dt_count,
            edges: graph.edge_count(),
            extra: list(&extra, LIST_LIMIT),
            extra_contacts: list(&extra_contacts, LIST_LIMIT),
            extra_count: extra.len(),
            missing: list(&missing, LIST_LIMIT),
            missing_count: missing.len(),
            tie_count: spade.ties.len() + extra_ties,
        },
    ));
    let note = missing_note(&not_delaunay);
    if ok {
        return holds(
            witness,
            format!("Γ has exactly the edges of a Delaunay triangulation (spade, exact predicates){}{note}", tie_note(spade.ties.len())),
        );
    }
    let mut reasons = Vec::new();
    if !missing.is_empty() {
        reasons.push(format!(
            "{} Delaunay edge(s) are missing from Γ (first {:?})",
            missing.len(),
            missing[0]
        ));
    }
    if !extra.is_empty() {
        reasons.push(format!(
            "{} edge(s) of Γ are not Delaunay (first {:?}){}",
            extra.len(),
            extra[0],
            if extra_contacts.is_empty() {
                String::new()
            } else {
                format!(
                    ", {} of them real contacts of touching disks that the Delaunay graph misses (polydisperse)",
                    extra_contacts.len()
                )
            }
        ));
    }
    if reasons.is_empty() {
        reasons.push(format!(
            "Γ has {} edges, a Delaunay triangulation {dt_count}: cocircular ties are left unresolved",
            graph.edge_count()
        ));
    }
    fails(
        witness,
        format!("Γ is not the Delaunay graph: {}{note}", reasons.join("; ")),
    )
}
