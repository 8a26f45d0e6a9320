//! What the solid network holds together: its rigid clusters, its rattlers, its floppy modes and
//! whether a rigid cluster joins two walls.
//!
//! The network is the solid contacts of a solution, with each boundary group one rigid body.
//! *Rattlers* are the interior disks left with fewer than two non-collinear solid contacts once
//! the rattlers next to them are taken out (Theorem 5.1 says there are none under its
//! hypotheses); their contacts belong to no cluster. The rest is decomposed by the (2,3) pebble
//! game into rigid clusters, which partition the solid contacts: generic rigidity of the graph,
//! as in rigidity percolation (Jacobs and Thorpe). Floppy modes count the motions of the
//! interior disks that the solid contacts leave free with the boundary prescribed,
//! `2n − rank R_S`: generically by the game, and numerically at the actual positions by a dense
//! SVD on small scenes.

use nalgebra::{DMatrix, Vector2};
use serde::{Deserialize, Serialize};

use crate::analysis::{spans_plane, ContactState, State, COLLINEARITY_TOLERANCE};
use crate::checks::pebble::{play, RANK_TOLERANCE};
use crate::model::boundary::Boundary;
use crate::model::graph::ContactGraph;
use crate::model::problem::Problem;

/// Unknowns `2n` up to which the floppy modes are also counted numerically (a dense SVD).
pub const DENSE_UNKNOWNS: usize = 800;

/// One rigid cluster.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Cluster {
    /// Its particles, ascending.
    pub particles: Vec<usize>,
    /// The solid contacts it holds.
    pub contacts: usize,
    /// The boundary groups it touches, in scene order.
    pub groups: Vec<String>,
}

/// `2n − rank` of the solid rows of `R`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FloppyModes {
    /// `2n`.
    pub unknowns: usize,
    /// For generic positions of the same graph (the pebble game).
    pub generic: usize,
    /// At the actual positions (dense SVD, rank at `1e-9 σ_max`); `None` above
    /// [`DENSE_UNKNOWNS`].
    pub numerical: Option<usize>,
    /// What was computed, and whether the two differ.
    pub detail: String,
}

/// Whether one rigid cluster joins two named groups.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Percolation {
    /// The two groups.
    pub groups: [String; 2],
    /// Whether a cluster touches both.
    pub holds: bool,
    /// The clusters that do.
    pub clusters: Vec<usize>,
}

/// The decomposition of a solution's solid network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RigidClusters {
    /// The clusters, largest (in particles) first; a cluster's id is its index here.
    pub clusters: Vec<Cluster>,
    /// The cluster of each contact, canonical edge order (`None`: not solid, or a rattler's).
    pub contact_cluster: Vec<Option<usize>>,
    /// The clusters of each particle (several at a hinge, none for a rattler).
    pub particle_clusters: Vec<Vec<usize>>,
    /// The rattlers, ascending.
    pub rattlers: Vec<usize>,
    /// The floppy modes.
    pub floppy_modes: FloppyModes,
    /// The answer for `[outputs] percolates`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub percolates: Option<Percolation>,
    /// Undecided contacts (an uncertified answer), counted as not solid.
    pub undecided_contacts: usize,
}

/// The rattlers: interior disks without two non-collinear solid contacts to disks that are not
/// rattlers themselves, found by peeling until none is left.
fn rattlers(
    graph: &ContactGraph,
    boundary: &Boundary,
    directions: &[Vector2<f64>],
    solid: &[bool],
) -> Vec<bool> {
    let n = graph.vertex_count();
    let mut out = vec![false; n];
    let mut queue: Vec<usize> = boundary.interior.clone();
    let mut queued = vec![false; n];
    for &i in &queue {
        queued[i] = true;
    }
    while let Some(i) = queue.pop() {
        queued[i] = false;
        if out[i] {
            continue;
        }
        let dirs: Vec<Vector2<f64>> = graph
            .incident(i)
            .iter()
            .filter(|&&(j, e)| solid[e] && !out[j])
            .map(|&(_, e)| directions[e])
            .collect();
        if spans_plane(&dirs, COLLINEARITY_TOLERANCE) {
            continue;
        }
        out[i] = true;
        for &(j, e) in graph.incident(i) {
            if solid[e] && !out[j] && !queued[j] && !boundary.is_boundary(j) {
                queued[j] = true;
                queue.push(j);
            }
        }
    }
    out
}

/// `2n − rank` of the rows of `problem` on `solid` contacts, by a dense SVD.
fn numerical_floppy(problem: &Problem, solid: &[bool]) -> usize {
    let unknowns = problem.unknowns();
    let rows: Vec<_> = problem.rows.iter().filter(|r| solid[r.edge]).collect();
    if unknowns == 0 {
        return 0;
    }
    let mut m = DMatrix::<f64>::zeros(rows.len().max(1), unknowns);
    for (k, row) in rows.iter().enumerate() {
        for (end, sign) in [(row.to, 1.0), (row.from, -1.0)] {
            if let Some(c) = end {
                m[(k, 2 * c)] += sign * row.q.x;
                m[(k, 2 * c + 1)] += sign * row.q.y;
            }
        }
    }
    let sigma = m.singular_values();
    let largest = sigma.iter().copied().fold(0.0, f64::max);
    let rank = sigma
        .iter()
        .filter(|&&s| largest > 0.0 && s > RANK_TOLERANCE * largest)
        .count();
    unknowns - rank
}

/// Decomposes the solid network of `states` (module doc); `percolates` names two groups to be
/// joined by one cluster.
///
/// # Examples
/// ```
/// let mut scene = granet::Scene::default_scene();
/// scene.outputs.rigid_clusters = true;
/// let report = granet::run(&scene)?;
/// let clusters = report.rigid_clusters.expect("asked for");
/// assert!(clusters.rattlers.is_empty());
/// assert_eq!(clusters.contact_cluster.len(), report.edges);
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// The pebble game twice, linear in practice for packings; a dense SVD of the solid rows when
/// `2n <=` [`DENSE_UNKNOWNS`].
pub fn rigid_clusters(
    problem: &Problem,
    graph: &ContactGraph,
    boundary: &Boundary,
    states: &[ContactState],
    percolates: Option<&[String; 2]>,
) -> RigidClusters {
    let n = graph.vertex_count();
    let solid: Vec<bool> = states.iter().map(|s| s.state == State::Solid).collect();
    let undecided_contacts = states
        .iter()
        .filter(|s| s.state == State::Undecided)
        .count();
    let rattler = rattlers(graph, boundary, &problem.directions, &solid);
    let found = play_network(graph, boundary, &solid, &rattler);
    let ranked = largest_first(&found, boundary, n);
    let percolates = percolates.map(|pair| percolation(&ranked.clusters, pair));
    RigidClusters {
        clusters: ranked.clusters,
        contact_cluster: ranked.contact_cluster,
        particle_clusters: ranked.particle_clusters,
        rattlers: (0..n).filter(|&i| rattler[i]).collect(),
        floppy_modes: floppy_modes(problem, graph, boundary, &solid),
        percolates,
        undecided_contacts,
    }
}

/// The subgraph of `graph` on the contacts `keep` accepts. The games run on such subgraphs
/// themselves, so that their breadth-first order follows the contacts they play (most disks
/// then arrive by two contacts into a rigid region, and no search is needed for them).
fn subgraph(graph: &ContactGraph, keep: impl Fn(usize) -> bool) -> ContactGraph {
    ContactGraph::from_edges(
        graph.vertex_count(),
        graph
            .edges()
            .iter()
            .enumerate()
            .filter(|&(e, _)| keep(e))
            .map(|(_, &pair)| pair),
    )
}

/// The clusters as the pebble game finds them, in its order.
struct Found {
    /// Each cluster's particles.
    particles: Vec<Vec<usize>>,
    /// The cluster of each contact of the whole graph, in edge order.
    of_edge: Vec<Option<usize>>,
}

/// Plays the pebble game on the solid contacts between disks that are not rattlers, each
/// boundary group one rigid body, and reads off its clusters.
fn play_network(
    graph: &ContactGraph,
    boundary: &Boundary,
    solid: &[bool],
    rattler: &[bool],
) -> Found {
    let network = subgraph(graph, |e| {
        let [i, j] = graph.edges()[e];
        solid[e] && !rattler[i] && !rattler[j]
    });
    let bodies: Vec<Vec<usize>> = boundary.groups.iter().map(|g| g.members.clone()).collect();
    let started = std::time::Instant::now();
    let mut played = play(&network, &bodies, |_, _| false);
    let game = started.elapsed().as_secs_f64();
    let (of_network_edge, particles) = played.game.clusters(&network, |_| true);
    log::info!(
        "clusters: {} found, pebble game {game:.2} s, cluster search {:.2} s ({} search steps)",
        particles.len(),
        started.elapsed().as_secs_f64() - game,
        played.game.work
    );
    let mut of_edge: Vec<Option<usize>> = vec![None; graph.edge_count()];
    for (f, &[i, j]) in network.edges().iter().enumerate() {
        let e = graph.edge_id(i, j).expect("an edge of the graph");
        of_edge[e] = of_network_edge[f];
    }
    Found { particles, of_edge }
}

/// The clusters numbered largest first, and what each contact and particle belongs to.
struct Ranked {
    /// The clusters, largest first.
    clusters: Vec<Cluster>,
    /// The cluster of each contact.
    contact_cluster: Vec<Option<usize>>,
    /// The clusters of each of the `n` particles.
    particle_clusters: Vec<Vec<usize>>,
}

/// Numbers the `found` clusters largest first (ties by the first particle) and describes each:
/// its particles, its contacts and the groups it touches.
fn largest_first(found: &Found, boundary: &Boundary, n: usize) -> Ranked {
    let found_particles = &found.particles;
    let mut order: Vec<usize> = (0..found_particles.len()).collect();
    order.sort_by(|&a, &b| {
        found_particles[b]
            .len()
            .cmp(&found_particles[a].len())
            .then(found_particles[a].cmp(&found_particles[b]))
    });
    let mut renumber = vec![0; found_particles.len()];
    for (new, &old) in order.iter().enumerate() {
        renumber[old] = new;
    }
    let contact_cluster: Vec<Option<usize>> = found
        .of_edge
        .iter()
        .map(|c| c.map(|c| renumber[c]))
        .collect();
    let mut contacts = vec![0usize; found_particles.len()];
    for c in contact_cluster.iter().flatten() {
        contacts[*c] += 1;
    }
    let mut particle_clusters = vec![Vec::new(); n];
    let clusters: Vec<Cluster> = order
        .iter()
        .enumerate()
        .map(|(id, &old)| {
            let particles = found_particles[old].clone();
            for &i in &particles {
                particle_clusters[i].push(id);
            }
            Cluster {
                groups: touched_groups(&particles, boundary),
                particles,
                contacts: contacts[id],
            }
        })
        .collect();
    Ranked {
        clusters,
        contact_cluster,
        particle_clusters,
    }
}

/// The names of the boundary groups `particles` touch, in scene order.
fn touched_groups(particles: &[usize], boundary: &Boundary) -> Vec<String> {
    let mut touched: Vec<usize> = particles
        .iter()
        .filter_map(|&i| boundary.group_of[i])
        .collect();
    touched.sort_unstable();
    touched.dedup();
    touched
        .into_iter()
        .map(|g| boundary.groups[g].name.clone())
        .collect()
}

/// The floppy modes of every solid row with the boundary pinned as in the reduced problem:
/// generically by the pebble game, and at the actual positions by a dense SVD when `2n <=`
/// [`DENSE_UNKNOWNS`].
fn floppy_modes(
    problem: &Problem,
    graph: &ContactGraph,
    boundary: &Boundary,
    solid: &[bool],
) -> FloppyModes {
    let n = graph.vertex_count();
    let ground: Vec<usize> = (0..n).filter(|&i| boundary.is_boundary(i)).collect();
    let pinned = if ground.len() >= 2 {
        vec![ground]
    } else {
        Vec::new()
    };
    let started = std::time::Instant::now();
    let rows = subgraph(graph, |e| {
        let [i, j] = graph.edges()[e];
        solid[e] && !(boundary.is_boundary(i) && boundary.is_boundary(j))
    });
    let pinned_game = play(&rows, &pinned, |_, _| false);
    let generic_rank = pinned_game.accepted;
    log::info!(
        "clusters: floppy modes by the pebble game with the boundary pinned, {:.2} s ({} search steps)",
        started.elapsed().as_secs_f64(),
        pinned_game.game.work
    );
    let unknowns = problem.unknowns();
    let generic = unknowns - generic_rank.min(unknowns);
    let numerical = (unknowns <= DENSE_UNKNOWNS).then(|| numerical_floppy(problem, solid));
    let detail = match numerical {
        None => format!(
            "generic (pebble game) only: 2n = {unknowns} is above the dense SVD's {DENSE_UNKNOWNS}"
        ),
        Some(k) if k == generic => {
            "the pebble game and the dense SVD of the solid rows agree".to_string()
        }
        Some(k) => format!(
            "they differ: {k} at the actual positions against {generic} for generic ones (special \
             positions, such as collinear contacts, add motions)"
        ),
    };
    FloppyModes {
        unknowns,
        generic,
        numerical,
        detail,
    }
}

/// Whether one of `clusters` touches both groups of `pair`, and which do.
fn percolation(clusters: &[Cluster], [a, b]: &[String; 2]) -> Percolation {
    let joined: Vec<usize> = clusters
        .iter()
        .enumerate()
        .filter(|(_, c)| c.groups.contains(a) && c.groups.contains(b))
        .map(|(id, _)| id)
        .collect();
    Percolation {
        groups: [a.clone(), b.clone()],
        holds: !joined.is_empty(),
        clusters: joined,
    }
}
