//! The hypothesis checks of `granet::unstable::checks`: positive and negative constructed cases for every
//! check, and randomized comparisons against independent methods (dense SVD, brute force).

use granet::output::Check;
use granet::scene::{Delta, Effects, GroupSpec, ModelSpec};
use granet::unstable::boundary::Boundary;
use granet::unstable::checks::planar::{self, Embedding};
use granet::unstable::checks::witness::{self, Witness};
use granet::unstable::checks::{construct, geometry, regular, rigidity};
use granet::unstable::graph::ContactGraph;
use granet::unstable::packing::Packing;
use granet::unstable::problem::Problem;
use granet::{Built, Scene};
use nalgebra::{DMatrix, Point2, Vector2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

const NAMES: [&str; 11] = [
    "triangulation",
    "delaunay",
    "sequential_triangles",
    "boundary_adjacency",
    "cell_connected",
    "anchored",
    "full_rank",
    "a1_unconstrained_infeasible",
    "a1_feasible",
    "a3_gaps",
    "generic_prestress",
];

// ---------------------------------------------------------------------------------------------
// Fixtures

/// A `Built` straight from points, edges (no validation: crossings allowed) and one boundary
/// group, radius 0.5, δ = 0.75.
fn raw(points: &[[f64; 2]], edges: &[[usize; 2]], boundary: &[usize]) -> Built {
    let n = points.len();
    let packing = Packing::new(
        points.iter().map(|p| Point2::new(p[0], p[1])).collect(),
        vec![0.5; n],
    )
    .expect("valid points");
    let graph = ContactGraph::from_edges(n, edges.iter().copied());
    let groups = if boundary.is_empty() {
        vec![]
    } else {
        vec![GroupSpec {
            particles: Some(boundary.to_vec()),
            ..GroupSpec::default()
        }]
    };
    let boundary = Boundary::from_spec(&packing, &groups).expect("valid groups");
    let delta = vec![0.75; graph.edge_count()];
    Built {
        packing,
        graph,
        boundary,
        delta,
    }
}

fn emb(b: &Built) -> Embedding {
    Embedding::new(&b.packing.centres, &b.graph)
}

/// The `kind` words of the witnesses that have one.
const KINDS: [&str; 14] = [
    "too_small",
    "overlapping_edges",
    "disconnected",
    "crossing",
    "edge_through_centre",
    "non_triangular_faces",
    "pinched_boundary",
    "reflex_boundary_vertex",
    "boundary_winds",
    "boundary_inside",
    "not_locally_delaunay",
    "differs_from_delaunay",
    "not_covered",
    "components",
];

fn kind(c: &Check) -> &'static str {
    let word = witness_of(c)["kind"].clone();
    KINDS.into_iter().find(|k| word == *k).unwrap_or("")
}

/// The witness as the result JSON holds it.
fn witness_of(c: &Check) -> Value {
    c.witness.to_json()
}

fn all(scene: &Scene) -> (Built, granet::output::Hypotheses) {
    let built = Built::new(scene).expect("scene builds");
    let h = granet::unstable::checks::hypotheses(&built, scene);
    (built, h)
}

fn hex(nx: usize, ny: usize, jitter: f64, delta: &str) -> Scene {
    Scene::from_toml_str(&format!(
        r#"
        [packing]
        generator = {{ kind = "hex", nx = {nx}, ny = {ny}, radius = 0.5, jitter = {jitter}, seed = 2 }}
        [[groups]]
        side = "bottom"
        [[groups]]
        side = "top"
        translate = [0.02, 0.03]
        [[groups]]
        side = "left"
        translate = [0.01, 0.015]
        [[groups]]
        side = "right"
        translate = [0.01, 0.015]
        [model]
        delta = {delta}
        "#
    ))
    .expect("valid scene")
}

/// The paper's Fig. 3c: a boundary triangle A B C with a small free triangle p q r whose
/// vertices sit on its sides, so each joins the rest by a pair of collinear edges.
fn fig3c() -> Built {
    // A, B, C, p (on CA), q (on AB), r (on BC); midpoints are exact in binary.
    let pts = [
        [0.0, 0.0],
        [4.0, 0.0],
        [2.0, 3.5],
        [1.0, 1.75],
        [2.0, 0.0],
        [3.0, 1.75],
    ];
    let edges = [
        [0, 4],
        [4, 1],
        [1, 5],
        [5, 2],
        [2, 3],
        [3, 0],
        [3, 4],
        [4, 5],
        [5, 3],
    ];
    raw(&pts, &edges, &[0, 1, 2])
}

fn random_points(rng: &mut ChaCha8Rng, n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|_| [rng.random::<f64>() * 10.0, rng.random::<f64>() * 10.0])
        .collect()
}

fn delaunay_built(points: &[[f64; 2]], boundary: &[usize]) -> Built {
    let centres: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let g = granet::unstable::graph::delaunay(&centres);
    raw(points, g.edges(), boundary)
}

// ---------------------------------------------------------------------------------------------
// Whole scenes

#[test]
fn regular_scenes_satisfy_every_hypothesis() {
    for (nx, ny, jitter, seed) in [
        (5, 4, 0.0, 0),
        (8, 6, 0.05, 1),
        (9, 7, 0.1, 2),
        (9, 7, 0.1, 3),
        (12, 5, 0.1, 4),
    ] {
        let scene = construct::regular_scene(nx, ny, 0.5, jitter, seed, 1e4).expect("valid");
        let (_, h) = all(&scene);
        assert_eq!(h.iter().count(), NAMES.len());
        for name in NAMES {
            let c = &h[name];
            assert_eq!(
                c.holds,
                Some(true),
                "{nx}x{ny} jitter {jitter} seed {seed}: {name}: {c:?}"
            );
        }
    }
}

#[test]
fn regular_scene_many_jitters_stay_delaunay() {
    for seed in 0..20 {
        let scene = construct::regular_scene(10, 10, 0.37, 0.1, seed, 1e4).expect("valid");
        let built = Built::new(&scene).expect("builds");
        let e = emb(&built);
        assert!(e.is_triangulation(), "seed {seed}");
        assert_eq!(
            planar::delaunay(&built, &e, 1e-6).holds,
            Some(true),
            "seed {seed}"
        );
        assert_eq!(regular::boundary_adjacency(&built).holds, Some(true));
        assert_eq!(geometry::a3_gaps(&built).holds, Some(true));
    }
}

#[test]
fn regular_scene_rejects_bad_input() {
    assert!(construct::regular_scene(2, 5, 0.5, 0.0, 0, 1e4).is_err());
    assert!(construct::regular_scene(5, 5, -1.0, 0.0, 0, 1e4).is_err());
    assert!(construct::regular_scene(5, 5, f64::NAN, 0.0, 0, 1e4).is_err());
    assert!(construct::regular_scene(5, 5, 0.5, 0.3, 0, 1e4).is_err());
    assert!(construct::regular_scene(5, 5, 0.5, 0.0, 0, 0.0).is_err());
    assert!(construct::regular_scene(100_000, 100_000, 0.5, 0.0, 0, 1.0).is_err());
}

#[test]
fn hex_rectangle_breaks_boundary_adjacency_a3_and_hull() {
    let (built, h) = all(&hex(8, 8, 0.0, "{ uniform = [0.5, 1.0], seed = 4 }"));
    // (ii): the second disk of an odd row touches the left wall through one particle only.
    let c = &h["boundary_adjacency"];
    assert_eq!(c.holds, Some(false));
    let first = witness_of(c)["vertices"][0].clone();
    assert_eq!(first["boundary_neighbours"].as_array().unwrap().len(), 1);
    let v = first["vertex"].as_u64().unwrap() as usize;
    assert!(!built.boundary.is_boundary(v));
    // A3: the hull edge across an indented disk leaves a gap of (sqrt 3 - 1) a > a... = 1.46 a.
    let c = &h["a3_gaps"];
    assert_eq!(c.holds, Some(false));
    assert!(witness_of(c)["widest"]["gap"].as_f64().unwrap() > 0.5);
    // The indented side particles are boundary particles off the outer face.
    let c = &h["triangulation"];
    assert_eq!(c.holds, Some(false));
    assert_eq!(kind(c), "boundary_inside");
    for name in [
        "delaunay",
        "sequential_triangles",
        "anchored",
        "full_rank",
        "cell_connected",
        "generic_prestress",
    ] {
        assert_eq!(h[name].holds, Some(true), "{name}: {:?}", h[name]);
    }
}

#[test]
fn default_scene_hypotheses() {
    let scene = Scene::default_scene();
    let (_, h) = all(&scene);
    for name in ["boundary_adjacency", "a3_gaps", "triangulation"] {
        assert_eq!(h[name].holds, Some(false), "{name}");
    }
    for name in [
        "delaunay",
        "sequential_triangles",
        "cell_connected",
        "anchored",
        "full_rank",
        "a1_unconstrained_infeasible",
        "a1_feasible",
        "generic_prestress",
    ] {
        assert_eq!(h[name].holds, Some(true), "{name}: {:?}", h[name]);
    }
}

#[test]
fn uniform_delta_on_a_perfect_lattice_is_not_generic() {
    let mut scene = construct::regular_scene(6, 6, 0.5, 0.0, 0, 1e4).expect("valid");
    scene.model.delta = Delta::Constant(1.0);
    let built = Built::new(&scene).expect("builds");
    let c = geometry::generic_prestress(&built);
    assert_eq!(c.holds, Some(false));
    // Every interior vertex of the lattice has a full hexagonal star: v_i = 0.
    assert_eq!(witness_of(&c)["count"], 16);
    assert!(witness_of(&c)["vertices"][0]["edge"].is_null());
    // Jitter or random δ make it generic.
    let scene = construct::regular_scene(6, 6, 0.5, 0.0, 0, 1e4).expect("valid");
    assert_eq!(
        geometry::generic_prestress(&Built::new(&scene).unwrap()).holds,
        Some(true)
    );
}

#[test]
fn prestress_parallel_to_an_edge_is_not_generic() {
    // v_0 = sum of unit vectors to its five neighbours points along -(0, 1): parallel to 0 -> 2.
    let pts = [
        [0.0, 0.0],
        [1.0, 0.0],
        [0.0, 1.0],
        [-1.0, 0.0],
        [-0.5, -1.0],
        [0.5, -1.0],
    ];
    let edges = [
        [0, 1],
        [0, 2],
        [0, 3],
        [0, 4],
        [0, 5],
        [1, 2],
        [2, 3],
        [3, 4],
        [4, 5],
        [5, 1],
    ];
    let built = raw(&pts, &edges, &[1, 2, 3, 4, 5]);
    let c = geometry::generic_prestress(&built);
    assert_eq!(c.holds, Some(false), "{c:?}");
    assert_eq!(witness_of(&c)["vertices"][0]["vertex"], 0);
    assert_eq!(
        witness_of(&c)["vertices"][0]["edge"],
        serde_json::json!([0, 2])
    );
    // Unequal δ breaks the symmetry.
    let mut b2 = built.clone();
    b2.delta = (0..b2.graph.edge_count())
        .map(|e| 0.5 + 0.05 * e as f64)
        .collect();
    assert_eq!(geometry::generic_prestress(&b2).holds, Some(true));
}

// ---------------------------------------------------------------------------------------------
// triangulation

#[test]
fn triangulation_witnesses() {
    // Square with both diagonals: a crossing pair.
    let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let b = raw(&sq, &[[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [1, 3]], &[]);
    let c = planar::triangulation(&b, &emb(&b));
    assert_eq!((c.holds, kind(&c)), (Some(false), "crossing"), "{c:?}");
    let pair: Vec<Value> = witness_of(&c)["edges"].as_array().unwrap().clone();
    assert!(pair.contains(&serde_json::json!([0, 2])) && pair.contains(&serde_json::json!([1, 3])));

    // Non-convex domain (a dart): reflex corner at vertex 1.
    let dart = [[0.0, 0.0], [2.0, 1.0], [4.0, 0.0], [2.0, 3.0]];
    let b = raw(
        &dart,
        &[[0, 1], [1, 2], [2, 3], [3, 0], [1, 3]],
        &[0, 1, 2, 3],
    );
    let c = planar::triangulation(&b, &emb(&b));
    assert_eq!(
        (c.holds, kind(&c)),
        (Some(false), "reflex_boundary_vertex"),
        "{c:?}"
    );
    assert_eq!(witness_of(&c)["vertex"], 1);

    // An annulus: the hole is a non-triangular bounded face.
    let ring = [
        [0.0, 0.0],
        [3.0, 0.0],
        [3.0, 3.0],
        [0.0, 3.0],
        [1.0, 1.0],
        [2.0, 1.0],
        [2.0, 2.0],
        [1.0, 2.0],
    ];
    let ring_edges = [
        [0, 1],
        [1, 2],
        [2, 3],
        [3, 0],
        [4, 5],
        [5, 6],
        [6, 7],
        [7, 4],
        [0, 4],
        [1, 5],
        [2, 6],
        [3, 7],
        [0, 5],
        [1, 6],
        [2, 7],
        [3, 4],
    ];
    let b = raw(&ring, &ring_edges, &[0, 1, 2, 3]);
    let c = planar::triangulation(&b, &emb(&b));
    assert_eq!(
        (c.holds, kind(&c)),
        (Some(false), "non_triangular_faces"),
        "{c:?}"
    );
    let hole: Vec<u64> = witness_of(&c)["faces"][0]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    let mut sorted = hole.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, vec![4, 5, 6, 7]);

    // An edge through a centre.
    let line = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0]];
    let b = raw(&line, &[[0, 2], [0, 3], [2, 3], [1, 3]], &[]);
    let c = planar::triangulation(&b, &emb(&b));
    assert_eq!(
        (c.holds, kind(&c)),
        (Some(false), "edge_through_centre"),
        "{c:?}"
    );
    assert_eq!(witness_of(&c)["edge"], serde_json::json!([0, 2]));

    // Overlapping collinear edges.
    let b = raw(&line, &[[0, 1], [0, 2], [1, 3], [2, 3], [0, 3]], &[]);
    let c = planar::triangulation(&b, &emb(&b));
    assert_eq!(
        (c.holds, kind(&c)),
        (Some(false), "overlapping_edges"),
        "{c:?}"
    );

    // An isolated vertex.
    let b = raw(
        &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [5.0, 5.0]],
        &[[0, 1], [1, 2], [2, 0]],
        &[],
    );
    let c = planar::triangulation(&b, &emb(&b));
    assert_eq!((c.holds, kind(&c)), (Some(false), "disconnected"), "{c:?}");
    assert_eq!(witness_of(&c)["vertices"], serde_json::json!([3]));

    // Two triangles pinched at a vertex.
    let b = bowtie();
    let c = planar::triangulation(&b, &emb(&b));
    assert_eq!(
        (c.holds, kind(&c)),
        (Some(false), "pinched_boundary"),
        "{c:?}"
    );

    // Too small.
    let b = raw(&[[0.0, 0.0], [1.0, 0.0]], &[[0, 1]], &[]);
    assert_eq!(planar::triangulation(&b, &emb(&b)).holds, Some(false));

    // Positive: Fig. 3c is a triangulation of a convex triangle (straight angles allowed), its
    // free vertices on the hull.
    let b = fig3c();
    let c = planar::triangulation(&b, &emb(&b));
    assert_eq!(c.holds, Some(true), "{c:?}");
    assert_eq!(witness_of(&c)["triangles"], 4);
    assert_eq!(witness_of(&c)["free_on_hull_count"], 3);
}

fn bowtie() -> Built {
    let pts = [[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [0.0, 2.0], [2.0, 2.0]];
    raw(&pts, &[[0, 1], [1, 2], [2, 0], [2, 3], [3, 4], [4, 2]], &[])
}

#[test]
fn random_delaunay_graphs_are_triangulations() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..30 {
        let n = rng.random_range(3..40);
        let pts = random_points(&mut rng, n);
        let b = delaunay_built(&pts, &[]);
        let e = emb(&b);
        assert!(e.is_triangulation(), "{:?}", e.defect());
        assert_eq!(
            e.triangles().len(),
            2 * n - 2 - e.outer_cycle().len(),
            "Euler for a triangulated disk"
        );
        assert_eq!(planar::delaunay(&b, &e, 1e-6).holds, Some(true));
        assert_eq!(regular::sequential_triangles(&b, &e).holds, Some(true));
    }
}

// ---------------------------------------------------------------------------------------------
// delaunay

#[test]
fn flipped_diagonal_is_not_delaunay() {
    // d lies outside the circumcircle of a b c: the diagonal a c is Delaunay, b d is not.
    let quad = [[0.0, 0.0], [4.0, 0.0], [4.0, 1.0], [0.0, 2.0]];
    let sides = [[0, 1], [1, 2], [2, 3], [3, 0]];
    let good = raw(
        &quad,
        &[sides[0], sides[1], sides[2], sides[3], [0, 2]],
        &[],
    );
    let c = planar::delaunay(&good, &emb(&good), 1e-6);
    assert_eq!(c.holds, Some(true), "{c:?}");
    let bad = raw(
        &quad,
        &[sides[0], sides[1], sides[2], sides[3], [1, 3]],
        &[],
    );
    let c = planar::delaunay(&bad, &emb(&bad), 1e-6);
    assert_eq!(c.holds, Some(false), "{c:?}");
    assert_eq!(
        witness_of(&c)["edges"][0]["edge"],
        serde_json::json!([1, 3])
    );
    assert_eq!(witness_of(&c)["count"], 1);
}

#[test]
fn cocircular_ties_are_reported_not_failed() {
    let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    for diag in [[0, 2], [1, 3]] {
        let b = raw(&sq, &[[0, 1], [1, 2], [2, 3], [3, 0], diag], &[]);
        let c = planar::delaunay(&b, &emb(&b), 1e-6);
        assert_eq!(c.holds, Some(true), "{c:?}");
        assert_eq!(witness_of(&c)["tie_count"], 1);
        assert!(c.detail.contains("tie"));
    }
}

#[test]
fn not_a_triangulation_is_compared_with_spade() {
    // The Delaunay triangulation of random points less one hull edge.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let pts = random_points(&mut rng, 12);
    let full = delaunay_built(&pts, &[]);
    let hull = emb(&full).outer_cycle().to_vec();
    let (a, b) = (hull[0] as usize, hull[1] as usize);
    let gone = [a.min(b), a.max(b)];
    let edges: Vec<[usize; 2]> = full
        .graph
        .edges()
        .iter()
        .copied()
        .filter(|&e| e != gone)
        .collect();
    let b = raw(&pts, &edges, &[]);
    let c = planar::delaunay(&b, &emb(&b), 1e-6);
    assert_eq!(c.holds, Some(false), "{c:?}");
    assert_eq!(witness_of(&c)["missing"], serde_json::json!([gone]));
    assert_eq!(witness_of(&c)["extra_count"], 0);
    // The touching rule on a loose hex packing misses the long Delaunay edges.
    let mut scene = hex(6, 6, 0.05, "0.75");
    scene.contacts.rule = granet::scene::ContactRule::Touching;
    scene.contacts.tolerance = 0.02;
    let built = Built::new(&scene).expect("builds");
    let c = planar::delaunay(&built, &emb(&built), 0.02);
    assert_eq!(c.holds, Some(false));
    assert!(witness_of(&c)["missing_count"].as_u64().unwrap() > 0);
}

fn polydisperse(rule: &str) -> Scene {
    Scene::from_toml_str(&format!(
        r#"
        [packing]
        particles = [[-1.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 0.3, 0.05], [0.0, -0.3, 0.05],
                     [0.0, 2.0, 0.5], [0.0, -2.0, 0.5]]
        [contacts]
        rule = "{rule}"
        "#
    ))
    .expect("valid")
}

#[test]
fn polydisperse_contact_missing_from_delaunay_is_reported() {
    // Disks 0 and 1 touch, but the small disks 2 and 3 sit in every circle through them.
    let scene = polydisperse("delaunay");
    let built = Built::new(&scene).expect("builds");
    let c = planar::delaunay(&built, &emb(&built), 1e-6);
    assert_eq!(c.holds, Some(true), "{c:?}");
    assert_eq!(
        witness_of(&c)["contacts_not_delaunay"],
        serde_json::json!([[0, 1]])
    );
    assert!(c.detail.contains("polydisperse"));
    // With the touching rule Γ has the real contact, which is not a Delaunay edge.
    let scene = polydisperse("touching");
    let built = Built::new(&scene).expect("builds");
    let c = planar::delaunay(&built, &emb(&built), 1e-6);
    assert_eq!(c.holds, Some(false));
    assert_eq!(
        witness_of(&c)["extra_contacts"],
        serde_json::json!([[0, 1]])
    );
}

// ---------------------------------------------------------------------------------------------
// Def. 4.2 (i)-(iii) and Γ_max

#[test]
fn fig3c_breaks_ii_iii_and_gamma_max() {
    let b = fig3c();
    let e = emb(&b);
    let c = regular::boundary_adjacency(&b);
    assert_eq!(c.holds, Some(false));
    assert_eq!(witness_of(&c)["count"], 3);
    assert_eq!(
        witness_of(&c)["vertices"][0]["reason"],
        "boundary edges collinear"
    );
    let c = regular::cell_connected(&b, &e, 100);
    assert_eq!(c.holds, Some(false), "{c:?}");
    assert_eq!(witness_of(&c)["X"], serde_json::json!([3, 4, 5]));
    let c = regular::anchored(&b);
    assert_eq!(c.holds, Some(false));
    assert_eq!(witness_of(&c)["unplaced"], serde_json::json!([3, 4, 5]));
    assert_eq!(regular::sequential_triangles(&b, &e).holds, Some(true));
    // Generically rigid; at these positions too (the midpoint triangle cannot move).
    let p = problem(&b);
    let dense = svd_rank(&p);
    let c = rigidity::full_rank(&b, &p);
    assert_eq!(c.holds, Some(dense == p.unknowns()), "{c:?}");
    assert_eq!(witness_of(&c)["pebble"]["generically_full"], true);
}

#[test]
fn sequential_triangles_cases() {
    // Two triangles joined at one vertex cannot be built sequentially.
    let b = bowtie();
    let c = regular::sequential_triangles(&b, &emb(&b));
    assert_eq!(c.holds, Some(false), "{c:?}");
    assert_eq!(witness_of(&c)["count"], 2);
    // A pendant edge is in no triangle.
    let b = raw(
        &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [2.0, 2.0]],
        &[[0, 1], [1, 2], [2, 0], [2, 3]],
        &[],
    );
    let c = regular::sequential_triangles(&b, &emb(&b));
    assert_eq!((c.holds, kind(&c)), (Some(false), "not_covered"), "{c:?}");
    assert_eq!(witness_of(&c)["edges"], serde_json::json!([[2, 3]]));
    // A non-convex domain is not a triangulation of a convex polygon, but its triangles still
    // build it (3-cycles path).
    let dart = [[0.0, 0.0], [2.0, 1.0], [4.0, 0.0], [2.0, 3.0]];
    let b = raw(&dart, &[[0, 1], [1, 2], [2, 3], [3, 0], [1, 3]], &[]);
    let c = regular::sequential_triangles(&b, &emb(&b));
    assert_eq!(c.holds, Some(true), "{c:?}");
    assert_eq!(witness_of(&c)["order"].as_array().unwrap().len(), 2);
    // The seed matters: from (1, 4, 5) nothing grows, from (1, 2, 3) everything does.
    let pts = [
        [0.0, 0.0],
        [1.0, 0.0],
        [2.0, 0.0],
        [3.0, 0.0],
        [4.0, 0.0],
        [5.0, 0.0],
    ];
    let b = raw(
        &pts,
        &[
            [1, 2],
            [1, 3],
            [2, 3],
            [2, 4],
            [3, 4],
            [1, 4],
            [1, 5],
            [4, 5],
            [0, 5],
            [0, 4],
        ],
        &[],
    );
    let c = regular::sequential_triangles(&b, &emb(&b));
    assert_eq!(c.holds, Some(true), "{c:?}");
}

#[test]
fn boundary_adjacency_and_anchored_on_regular_scene() {
    let scene = construct::regular_scene(7, 5, 0.5, 0.05, 9, 1e4).unwrap();
    let b = Built::new(&scene).unwrap();
    let c = regular::anchored(&b);
    assert_eq!(c.holds, Some(true));
    let Witness::Anchored(witness::Anchored::Placed {
        order: Some(order), ..
    }) = &c.witness
    else {
        panic!("{c:?}")
    };
    assert_eq!(order.len(), b.boundary.interior.len());
    // Each anchoring pair joins the vertex to vertices placed before it, non-collinearly.
    let mut placed: Vec<bool> = (0..b.packing.len())
        .map(|i| b.boundary.is_boundary(i))
        .collect();
    for row in order {
        let v = row.vertex;
        let ends: Vec<usize> = row
            .edges
            .iter()
            .map(|&[i, j]| {
                assert!(i == v || j == v);
                if i == v {
                    j
                } else {
                    i
                }
            })
            .collect();
        assert!(ends.iter().all(|&w| placed[w]));
        let c = &b.packing.centres;
        assert_ne!(
            granet::unstable::checks::predicates::orient2d(&c[ends[0]], &c[v], &c[ends[1]]),
            0
        );
        placed[v] = true;
    }
    assert_eq!(regular::boundary_adjacency(&b).holds, Some(true));
}

#[test]
fn cell_connected_limits() {
    let scene = construct::regular_scene(6, 6, 0.5, 0.0, 0, 1e4).unwrap();
    let b = Built::new(&scene).unwrap();
    let e = emb(&b);
    assert_eq!(regular::cell_connected(&b, &e, 100).holds, Some(true));
    let c = regular::cell_connected(&b, &e, 10);
    assert_eq!(c.holds, None);
    assert!(c.detail.contains("10 interior"), "{}", c.detail);
    let bt = bowtie();
    assert_eq!(regular::cell_connected(&bt, &emb(&bt), 100).holds, None);
}

/// Brute force: every subset of the interior vertices.
fn cell_brute(b: &Built) -> Option<Vec<usize>> {
    let pts: Vec<_> = b
        .packing
        .centres
        .iter()
        .map(|p| spade::Point2::new(p.x, p.y))
        .collect();
    use spade::Triangulation;
    let dt = spade::DelaunayTriangulation::<spade::Point2<f64>>::bulk_load_stable(pts).unwrap();
    let mut quads = Vec::new();
    for e in dt.undirected_edges() {
        let d = e.as_directed();
        if let (Some(c), Some(w)) = (d.opposite_vertex(), d.rev().opposite_vertex()) {
            quads.push([
                d.from().fix().index(),
                d.to().fix().index(),
                c.fix().index(),
                w.fix().index(),
            ]);
        }
    }
    let interior = &b.boundary.interior;
    let m = interior.len();
    for mask in 1u32..(1 << m) {
        if mask.count_ones() < 2 {
            continue;
        }
        let inx = |v: usize| b.boundary.column[v].is_some_and(|k| mask >> k & 1 == 1);
        // Connected?
        let members: Vec<usize> = interior.iter().copied().filter(|&v| inx(v)).collect();
        let mut seen = vec![members[0]];
        let mut k = 0;
        while k < seen.len() {
            let v = seen[k];
            k += 1;
            for &(w, _) in b.graph.incident(v) {
                if inx(w) && !seen.contains(&w) {
                    seen.push(w);
                }
            }
        }
        if seen.len() != members.len() {
            continue;
        }
        if quads
            .iter()
            .all(|q| q.iter().filter(|&&v| inx(v)).count() != 2)
        {
            return Some(members);
        }
    }
    None
}

#[test]
fn cell_connected_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (mut yes, mut no) = (0, 0);
    for case in 0..120 {
        let n = rng.random_range(6..13);
        let pts = random_points(&mut rng, n);
        let boundary: Vec<usize> = (0..n).filter(|_| rng.random::<f64>() < 0.35).collect();
        let b = delaunay_built(&pts, &boundary);
        let e = emb(&b);
        let c = regular::cell_connected(&b, &e, 100);
        let brute = cell_brute(&b);
        assert_eq!(
            c.holds,
            Some(brute.is_none()),
            "case {case}: {c:?} brute {brute:?}"
        );
        if c.holds == Some(false) {
            no += 1;
            // The witness is a violating set by the brute-force criterion too.
            let Witness::CellConnected(witness::CellConnected::Violation { x, .. }) = &c.witness
            else {
                panic!("case {case}: {c:?}")
            };
            assert!(x.len() >= 2 && x.iter().all(|&v| !b.boundary.is_boundary(v)));
        } else {
            yes += 1;
        }
    }
    assert!(
        yes > 10 && no > 10,
        "both outcomes exercised: {yes} yes, {no} no"
    );
}

// ---------------------------------------------------------------------------------------------
// full_rank

fn problem(b: &Built) -> Problem {
    Problem::assemble(
        &b.packing,
        &b.graph,
        &b.boundary,
        &b.delta,
        &ModelSpec::default(),
        &Effects::default(),
    )
}

fn dense_r(p: &Problem) -> DMatrix<f64> {
    let mut r = DMatrix::zeros(p.rows.len(), p.unknowns());
    for (i, j, v) in p.r_triplets() {
        r[(i, j)] += v;
    }
    r
}

fn singular_values(p: &Problem) -> Vec<f64> {
    let r = dense_r(p);
    if r.nrows() == 0 || r.ncols() == 0 {
        return vec![];
    }
    let mut s: Vec<f64> = r
        .svd(false, false)
        .singular_values
        .iter()
        .copied()
        .collect();
    s.sort_by(|a, b| b.total_cmp(a));
    s
}

fn svd_rank(p: &Problem) -> usize {
    let s = singular_values(p);
    let max = s.first().copied().unwrap_or(0.0);
    s.iter().filter(|&&x| x > 1e-9 * max).count()
}

#[test]
fn numerical_rank_matches_dense_svd() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let (mut full, mut deficient) = (0, 0);
    for case in 0..80 {
        let n = rng.random_range(4..11);
        let pts = random_points(&mut rng, n);
        let nb = rng.random_range(0..4.min(n));
        let boundary: Vec<usize> = (0..nb).collect();
        let mut edges = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                if rng.random::<f64>() < 0.45 {
                    edges.push([i, j]);
                }
            }
        }
        let b = raw(&pts, &edges, &boundary);
        let p = problem(&b);
        if p.unknowns() == 0 {
            continue;
        }
        let s = singular_values(&p);
        let rank = svd_rank(&p);
        let num = rigidity::numerical_rank(&p).expect("factorizes");
        let svd_full = rank == p.unknowns();
        assert_eq!(
            num.full, svd_full,
            "case {case}: {num:?} vs singular values {s:?}"
        );
        if svd_full {
            full += 1;
            let smin = s[p.unknowns() - 1];
            assert!(
                num.sigma_min >= smin * (1.0 - 1e-8),
                "case {case}: an upper bound"
            );
            assert!(
                num.sigma_min <= 1.5 * smin,
                "case {case}: {} vs {smin}",
                num.sigma_min
            );
            assert!(num.sigma_max <= s[0] * (1.0 + 1e-9) && num.sigma_max >= 0.8 * s[0]);
        } else {
            deficient += 1;
            // The vector is a mechanism: |R x| tiny.
            let r = dense_r(&p);
            let x = nalgebra::DVector::from_vec(num.vector.clone());
            assert!((r * x).norm() <= 1e-8 * s.first().copied().unwrap_or(1.0).max(1.0));
        }
    }
    assert!(
        full > 10 && deficient > 10,
        "{full} full, {deficient} deficient"
    );
}

#[test]
fn pebble_game_matches_numerical_rank_at_generic_positions() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let (mut full, mut deficient) = (0, 0);
    for case in 0..150 {
        let n = rng.random_range(3..12);
        let pts = random_points(&mut rng, n);
        let nb = rng.random_range(0..5.min(n));
        let boundary: Vec<usize> = (n - nb..n).collect();
        let p_edge = rng.random_range(0.2..0.8);
        let mut edges = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                if rng.random::<f64>() < p_edge {
                    edges.push([i, j]);
                }
            }
        }
        let b = raw(&pts, &edges, &boundary);
        let p = problem(&b);
        let game = rigidity::pebble_game(&b);
        let rank = svd_rank(&p);
        assert_eq!(
            game.generic_rank, rank,
            "case {case}: n {n}, boundary {nb}, edges {edges:?}"
        );
        assert_eq!(game.unknowns, p.unknowns());
        if game.generically_full() {
            full += 1;
            assert!(game.floppy.is_empty());
        } else {
            deficient += 1;
            if p.unknowns() > 0 {
                assert!(!game.floppy.is_empty(), "case {case}");
            }
        }
    }
    assert!(
        full > 20 && deficient > 20,
        "{full} full, {deficient} deficient"
    );
}

#[test]
fn pebble_game_on_lattices() {
    let scene = construct::regular_scene(20, 15, 0.5, 0.05, 3, 1e4).unwrap();
    let b = Built::new(&scene).unwrap();
    let game = rigidity::pebble_game(&b);
    assert!(game.generically_full());
    assert_eq!(game.components, Some(vec![300]));
    // Remove the walls but two: the rest of the lattice is still rigid relative to them.
    let built = raw(
        &b.packing
            .centres
            .iter()
            .map(|c| [c.x, c.y])
            .collect::<Vec<_>>(),
        b.graph.edges(),
        &[0, 1],
    );
    let game = rigidity::pebble_game(&built);
    assert!(game.generically_full());
    // A pendant vertex is floppy.
    let mut edges = b.graph.edges().to_vec();
    let n = b.packing.len();
    let mut pts: Vec<[f64; 2]> = b.packing.centres.iter().map(|c| [c.x, c.y]).collect();
    pts.push([-5.0, -5.0]);
    edges.push([0, n]);
    let built = raw(&pts, &edges, &[1, 2]);
    let game = rigidity::pebble_game(&built);
    assert!(!game.generically_full());
    assert_eq!(game.floppy, vec![n]);
}

#[test]
fn full_rank_reports_disagreement_at_special_positions() {
    // p between two walls on one line: generically pinned, but free to move sideways here.
    let b = raw(
        &[[-1.0, 0.0], [1.0, 0.0], [0.0, 0.0]],
        &[[0, 2], [1, 2]],
        &[0, 1],
    );
    let p = problem(&b);
    let c = rigidity::full_rank(&b, &p);
    assert_eq!(c.holds, Some(false), "{c:?}");
    assert_eq!(witness_of(&c)["agree"], false);
    assert_eq!(witness_of(&c)["pebble"]["generically_full"], true);
    assert_eq!(witness_of(&c)["numeric"]["mechanism"][0]["vertex"], 2);
    assert!(c.detail.contains("special"));
    // A pendant interior vertex: both say deficient, the game names it.
    let b = raw(
        &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [3.0, 3.0]],
        &[[0, 1], [1, 2], [2, 0], [2, 3]],
        &[0, 1, 2],
    );
    let c = rigidity::full_rank(&b, &problem(&b));
    assert_eq!(c.holds, Some(false));
    assert_eq!(witness_of(&c)["agree"], true);
    assert_eq!(witness_of(&c)["pebble"]["floppy"], serde_json::json!([3]));
    // Positive on a regular scene, with σ_min against the dense SVD.
    let scene = construct::regular_scene(6, 5, 0.5, 0.05, 1, 1e4).unwrap();
    let b = Built::new(&scene).unwrap();
    let p = problem(&b);
    let c = rigidity::full_rank(&b, &p);
    assert_eq!(c.holds, Some(true));
    let s = singular_values(&p);
    let est = witness_of(&c)["numeric"]["sigma_min"].as_f64().unwrap();
    let smin = *s.last().unwrap();
    assert!(
        est >= smin * (1.0 - 1e-8) && est <= 1.5 * smin,
        "{est} vs {smin}"
    );
}

// ---------------------------------------------------------------------------------------------
// A1, A3, no new contacts

#[test]
fn a1_cases() {
    let scene = construct::regular_scene(6, 5, 0.5, 0.05, 1, 1e4).unwrap();
    let (_, h) = all(&scene);
    assert_eq!(h["a1_unconstrained_infeasible"].holds, Some(true));
    assert_eq!(h["a1_feasible"].holds, Some(true));
    // Tiny pre-stress against the dilating walls: the spring network alone stretches every edge.
    let scene = construct::regular_scene(6, 5, 0.5, 0.05, 1, 1e-9).unwrap();
    let (_, h) = all(&scene);
    assert_eq!(
        h["a1_unconstrained_infeasible"].holds,
        Some(false),
        "{:?}",
        h["a1_unconstrained_infeasible"]
    );
    // Two walls squeezing a particle between them: no feasible point.
    let squeeze = Scene::from_toml_str(
        r#"
        [packing]
        particles = [[-1.0, 0.0, 0.5], [1.0, 0.0, 0.5], [0.0, 0.0, 0.5], [0.0, 1.0, 0.5]]
        [contacts]
        rule = "explicit"
        edges = [[0, 2], [1, 2], [2, 3]]
        [[groups]]
        particles = [0]
        translate = [0.1, 0.0]
        [[groups]]
        particles = [1]
        translate = [-0.1, 0.0]
        [[groups]]
        particles = [3]
        "#,
    )
    .unwrap();
    let (built, h) = all(&squeeze);
    let c = &h["a1_feasible"];
    assert_eq!(c.holds, Some(false), "{c:?}");
    // granet's interior point finds no point there, and says so within its iterations.
    let feasibility = built.assemble(&squeeze).without_objective();
    let found = granet::unstable::solver::ipm::feasible_point(
        &feasibility,
        1e-8,
        granet::unstable::checks::a1::FEASIBLE_ITERATIONS,
        &mut granet::unstable::solver::normal::Factorizer::new(&feasibility),
    );
    assert!(found.is_none(), "{found:?}");
    let Witness::A1Feasible(witness::A1Feasible {
        farkas_edges: edges,
    }) = &c.witness
    else {
        panic!("{c:?}")
    };
    assert!(edges.contains(&0) && edges.contains(&1), "{edges:?}");
    // The same walls moving the same way: the particle must move with them exactly, so the set
    // is one point (no interior for the interior point to step into); still feasible.
    let mut exact_fit = squeeze.clone();
    exact_fit.groups[1].translate = [0.1, 0.0];
    let (_, h) = all(&exact_fit);
    let c = &h["a1_feasible"];
    assert_eq!(c.holds, Some(true), "{c:?}");
}

/// `a1_feasible` decides as clarabel does on the zero-objective problem: on the scenes of
/// every drop-one strategy (eight each, `squeezed_scenes` infeasible by construction), the
/// check's answer is clarabel's status, whichever route decided it (granet's interior point
/// first, clarabel when it finds no point), and when the interior point decided, its point
/// satisfies the constraints, recomputed here. Each of the 80 feasible scenes is decided by the
/// interior point.
#[cfg(feature = "proptest")]
#[test]
fn a1_feasible_agrees_with_clarabel() {
    use granet::solver::Status;
    use proptest::strategy::{Strategy, ValueTree};
    let (mut by_interior, mut feasible) = (0, 0);
    for name in granet::strategies::HYPOTHESES {
        let strategy = granet::strategies::dropping(name, 6, 1e4..=1e7).expect("a known name");
        let mut runner = proptest::test_runner::TestRunner::deterministic();
        for case in 0..8 {
            let scene = strategy.new_tree(&mut runner).expect("a scene").current();
            let built = Built::new(&scene).expect("scene builds");
            let problem = built.assemble(&scene);
            let feasibility = problem.without_objective();
            let check = granet::unstable::checks::a1::a1_feasible(&problem, &scene);
            let clarabel = granet::unstable::solver::clarabel::solve(
                &feasibility,
                &granet::Settings::from_scene(&scene.solve),
            );
            let expected = match clarabel.status {
                Status::Optimal => Some(true),
                Status::Infeasible => Some(false),
                _ => None,
            };
            assert_eq!(
                check.holds, expected,
                "{name}, case {case}: {}",
                check.detail
            );
            feasible += usize::from(expected == Some(true));
            if check.detail.contains("granet's interior point,") {
                by_interior += 1;
                let mut factorizer =
                    granet::unstable::solver::normal::Factorizer::new(&feasibility);
                let (z, _) = granet::unstable::solver::ipm::feasible_point(
                    &feasibility,
                    scene.solve.tolerance,
                    granet::unstable::checks::a1::FEASIBLE_ITERATIONS,
                    &mut factorizer,
                )
                .expect("found once, found again");
                let theta = feasibility.theta(&z);
                let worst = theta.iter().fold(0.0f64, |m, &t| m.max(-t));
                let scale = theta.iter().fold(1.0f64, |m, &t| m.max(t.abs()));
                assert!(
                    worst <= scene.solve.tolerance * scale,
                    "{name}, case {case}"
                );
            }
        }
    }
    // The squeezed scenes are the infeasible ones; every feasible scene of these strategies
    // has an interior, so none needs clarabel.
    assert_eq!(feasible, 80);
    assert_eq!(by_interior, feasible);
}

#[test]
fn a3_gap_too_wide() {
    let mut scene = construct::regular_scene(6, 5, 0.5, 0.0, 1, 1e4).unwrap();
    scene.groups[1].translate = [0.0, 0.8];
    let b = Built::new(&scene).unwrap();
    let c = geometry::a3_gaps(&b);
    assert_eq!(c.holds, Some(false), "{c:?}");
    let Witness::A3Gaps(witness::A3Gaps {
        widest: Some(widest),
        ..
    }) = &c.witness
    else {
        panic!("{c:?}")
    };
    let edge = serde_json::json!(widest.edge);
    let top = &scene.groups[1].particles.as_ref().unwrap();
    let (i, j) = (
        edge[0].as_u64().unwrap() as usize,
        edge[1].as_u64().unwrap() as usize,
    );
    assert!(
        top.contains(&i) != top.contains(&j),
        "the gap opens between the top and a side wall"
    );
    // Nothing in contact: vacuous.
    let b = raw(
        &[[0.0, 0.0], [3.0, 0.0], [0.0, 3.0]],
        &[[0, 1], [1, 2], [0, 2]],
        &[0],
    );
    assert_eq!(geometry::a3_gaps(&b).holds, Some(true));
}

#[test]
fn no_new_contacts_cases() {
    let scene = construct::regular_scene(5, 4, 0.5, 0.0, 0, 1e4).unwrap();
    let b = Built::new(&scene).unwrap();
    let mut u = vec![Vector2::zeros(); b.packing.len()];
    let c = granet::unstable::checks::no_new_contacts(&b, &u);
    assert_eq!(c.holds, Some(true), "{c:?}");
    // Push particle (1, 1) towards its second neighbour (2, 2), which it does not touch.
    let (v, w) = (6, 12);
    assert!(b.graph.edge_id(v, w).is_none());
    let dir = (b.packing.centres[w] - b.packing.centres[v]).normalize();
    u[v] = 0.8 * dir;
    let c = granet::unstable::checks::no_new_contacts(&b, &u);
    assert_eq!(c.holds, Some(false), "{c:?}");
    assert_eq!(witness_of(&c)["pair"], serde_json::json!([6, 12]));
    assert_eq!(witness_of(&c)["already_in_reference"], false);
    // Bad input is undecided, not a panic.
    assert_eq!(
        granet::unstable::checks::no_new_contacts(&b, &u[..3]).holds,
        None
    );
    u[0] = Vector2::new(f64::NAN, 0.0);
    assert_eq!(
        granet::unstable::checks::no_new_contacts(&b, &u).holds,
        None
    );
}

#[test]
fn every_entry_has_a_reason() {
    for scene in [
        Scene::default_scene(),
        construct::regular_scene(5, 4, 0.5, 0.0, 0, 1e4).unwrap(),
    ] {
        let (_, h) = all(&scene);
        for name in NAMES {
            let c = &h[name];
            assert!(!c.detail.is_empty(), "{name}");
            if c.holds == Some(false) {
                assert!(!c.witness.is_none(), "{name}: a false carries a witness");
            }
        }
        // The JSON round-trips.
        let json = serde_json::to_string(&h).unwrap();
        let back: granet::output::Hypotheses = serde_json::from_str(&json).unwrap();
        assert_eq!(back, h);
    }
}

/// Every witness reads back from the result JSON as the type of its hypothesis: the checks of
/// scenes that break each hypothesis in turn survive a round trip through JSON unchanged, and
/// each failed check carries its witness.
#[test]
fn witnesses_round_trip_through_json() {
    use proptest::strategy::{Strategy, ValueTree};
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut failed = std::collections::BTreeSet::new();
    for name in granet::strategies::HYPOTHESES {
        let strategy = granet::strategies::dropping(name, 6, 1e4..=1e6).unwrap();
        for _ in 0..4 {
            let scene = strategy.new_tree(&mut runner).unwrap().current();
            let Ok(built) = Built::new(&scene) else {
                continue;
            };
            let mut h = granet::unstable::checks::hypotheses(&built, &scene);
            let still = vec![Vector2::zeros(); built.packing.len()];
            h.no_new_contacts = Some(geometry::no_new_contacts(&built, &still));
            let json = serde_json::to_string(&h).unwrap();
            let back: granet::output::Hypotheses = serde_json::from_str(&json).unwrap();
            assert_eq!(back, h, "{name}: {json}");
            for (hypothesis, c) in h.iter() {
                if c.holds == Some(false) {
                    failed.insert(hypothesis);
                    assert!(!c.witness.is_none(), "{hypothesis} fails without a witness");
                }
            }
        }
    }
    assert!(failed.len() >= 10, "{failed:?}");
}
