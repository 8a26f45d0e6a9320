//! Rigid clusters of the solid network (`[outputs] rigid_clusters`), checked by an independent
//! route: the rank of each cluster's own rigidity matrix by a dense SVD at the actual positions
//! (rigid: `2k − 3`; maximal: no solid neighbour joins without adding motion), the floppy modes
//! against the rank of the solid rows, the partition of the solid contacts, and the relation to
//! Theorem 5.1 on scenes that satisfy every hypothesis.

use std::collections::BTreeSet;

use granet::clusters::RigidClusters;
use granet::State;
use granet::{Built, Report, Scene};
use nalgebra::DMatrix;

fn with_clusters(mut scene: Scene) -> (Scene, Report, RigidClusters) {
    scene.outputs.rigid_clusters = true;
    scene.outputs.contacts = true;
    let report = granet::run(&scene).expect("the scene runs");
    let clusters = report.rigid_clusters.clone().expect("asked for");
    (scene, report, clusters)
}

/// The motions of `members` that their solid contacts leave free, beyond the three of a rigid
/// body: the corank of their rigidity matrix at the actual positions, by a dense SVD. Every
/// boundary group with members among them is one rigid body (three columns: a translation and
/// a rotation about its first member), every other particle two columns.
fn motions(built: &Built, solid: &[bool], members: &BTreeSet<usize>) -> usize {
    let centres = &built.packing.centres;
    let group_of = &built.boundary.group_of;
    let mut columns = 0;
    let mut column_of = std::collections::BTreeMap::new();
    let mut body_of = std::collections::BTreeMap::new();
    // A group with one member here is a point like any other.
    let shared = |g: usize| members.iter().filter(|&&p| group_of[p] == Some(g)).count() >= 2;
    for &p in members {
        match group_of[p].filter(|&g| shared(g)) {
            Some(g) => {
                let base = *body_of.entry(g).or_insert_with(|| {
                    columns += 3;
                    (columns - 3, p)
                });
                column_of.insert(p, Err(base));
            }
            None => {
                column_of.insert(p, Ok(columns));
                columns += 2;
            }
        }
    }
    let bars: Vec<(usize, usize)> = built
        .graph
        .edges()
        .iter()
        .enumerate()
        .filter(|(e, [i, j])| solid[*e] && members.contains(i) && members.contains(j))
        .map(|(_, &[i, j])| (i, j))
        .filter(|&(i, j)| group_of[i].is_none() || group_of[i] != group_of[j])
        .collect();
    let mut m = DMatrix::<f64>::zeros(bars.len().max(1), columns);
    for (r, &(i, j)) in bars.iter().enumerate() {
        let d = centres[j] - centres[i];
        let q = d / d.norm();
        for (p, sign) in [(j, 1.0), (i, -1.0)] {
            match column_of[&p] {
                Ok(c) => {
                    m[(r, c)] += sign * q.x;
                    m[(r, c + 1)] += sign * q.y;
                }
                // u_p = t + α K (x_p − x_0), K = [[0, 1], [−1, 0]].
                Err((c, first)) => {
                    let x = centres[p] - centres[first];
                    m[(r, c)] += sign * q.x;
                    m[(r, c + 1)] += sign * q.y;
                    m[(r, c + 2)] += sign * (q.x * x.y - q.y * x.x);
                }
            }
        }
    }
    let sv = m.singular_values();
    let max = sv.iter().copied().fold(0.0, f64::max);
    let rank = sv.iter().filter(|&&s| s > 1e-9 * max).count();
    (columns - rank).saturating_sub(3)
}

/// Every cluster is rigid and maximal, two share at most one particle, every solid contact of
/// a particle that is not a rattler is in exactly the cluster holding both its ends, and the
/// per-particle lists match.
fn check_decomposition(scene: &Scene, report: &Report, clusters: &RigidClusters) {
    let built = Built::new(scene).expect("builds");
    let contacts = report.contacts.as_ref().expect("contacts");
    let solid: Vec<bool> = contacts.iter().map(|c| c.state == State::Solid).collect();
    let rattler: BTreeSet<usize> = clusters.rattlers.iter().copied().collect();
    let sets: Vec<BTreeSet<usize>> = clusters
        .clusters
        .iter()
        .map(|c| c.particles.iter().copied().collect())
        .collect();
    for (k, members) in sets.iter().enumerate() {
        assert_eq!(
            motions(&built, &solid, members),
            0,
            "cluster {k} ({} particles) is rigid",
            members.len()
        );
        // Maximal: a solid neighbour outside does not join without a motion of its own.
        for &p in members {
            for &(q, e) in built.graph.incident(p) {
                if !solid[e] || members.contains(&q) || rattler.contains(&q) {
                    continue;
                }
                let mut more = members.clone();
                more.insert(q);
                assert!(
                    motions(&built, &solid, &more) > 0,
                    "cluster {k} is maximal: particle {q} does not join it"
                );
            }
        }
        for later in &sets[k + 1..] {
            assert!(
                members.intersection(later).count() <= 1,
                "clusters meet at a hinge at most"
            );
        }
    }
    for (e, &[i, j]) in built.graph.edges().iter().enumerate() {
        let expected = if solid[e] && !rattler.contains(&i) && !rattler.contains(&j) {
            let holding: Vec<usize> = (0..sets.len())
                .filter(|&k| sets[k].contains(&i) && sets[k].contains(&j))
                .collect();
            assert_eq!(holding.len(), 1, "contact ({i}, {j}) lies in one cluster");
            Some(holding[0])
        } else {
            None
        };
        assert_eq!(clusters.contact_cluster[e], expected, "contact ({i}, {j})");
    }
    for (p, of) in clusters.particle_clusters.iter().enumerate() {
        let expected: Vec<usize> = (0..sets.len()).filter(|&k| sets[k].contains(&p)).collect();
        assert_eq!(of, &expected, "particle {p}");
    }
    let total: usize = clusters.clusters.iter().map(|c| c.contacts).sum();
    assert_eq!(total, clusters.contact_cluster.iter().flatten().count());
}

#[test]
fn the_default_shear_box_decomposes_into_rigid_maximal_clusters() {
    let (scene, report, clusters) = with_clusters(Scene::default_scene());
    assert_eq!(
        report.solver.as_ref().map(|s| s.certificate.verified),
        Some(true)
    );
    check_decomposition(&scene, &report, &clusters);
    assert!(
        clusters.rattlers.is_empty(),
        "Theorem 5.1 holds on the default box"
    );
    assert!(clusters.clusters.len() > 1);
    let f = &clusters.floppy_modes;
    assert_eq!(f.numerical, Some(f.generic), "{}", f.detail);
}

#[test]
fn a_hinge_disk_between_two_walls_is_a_rattler() {
    // Disk 1 between two pinned disks on one line: two collinear contacts only.
    let particles = vec![[0.0, 0.0, 0.5], [1.0, 0.0, 0.5], [2.0, 0.0, 0.5]];
    let mut scene = Scene::default_scene();
    scene.packing = granet::scene::PackingSpec {
        particles: Some(particles),
        generator: None,
    };
    scene.contacts = granet::scene::ContactsSpec {
        rule: granet::scene::ContactRule::Explicit,
        edges: Some(vec![[0, 1], [1, 2]]),
        ..scene.contacts.clone()
    };
    scene.groups = vec![
        granet::scene::GroupSpec {
            name: Some("left".into()),
            particles: Some(vec![0]),
            translate: [0.0, 0.0],
            ..Default::default()
        },
        granet::scene::GroupSpec {
            name: Some("right".into()),
            particles: Some(vec![2]),
            translate: [0.0, 0.0],
            ..Default::default()
        },
    ];
    scene.model.d = 1.0;
    scene.outputs.percolates = Some(["left".into(), "right".into()]);
    let (_, report, clusters) = with_clusters(scene);
    let states: Vec<State> = report.contacts.unwrap().iter().map(|c| c.state).collect();
    assert_eq!(states, [State::Solid, State::Solid]);
    assert_eq!(clusters.rattlers, [1]);
    assert!(clusters.clusters.is_empty());
    assert_eq!(clusters.contact_cluster, [None, None]);
    // The disk slides across the line: one floppy mode at these positions, none generically.
    assert_eq!(clusters.floppy_modes.generic, 0);
    assert_eq!(clusters.floppy_modes.numerical, Some(1));
    assert!(clusters.floppy_modes.detail.contains("differ"));
    let percolation = clusters.percolates.expect("asked for");
    assert!(!percolation.holds && percolation.clusters.is_empty());
}

#[test]
fn percolation_names_groups_of_the_scene() {
    let mut scene = Scene::default_scene();
    scene.outputs.percolates = Some(["bottom".into(), "roof".into()]);
    let err = scene.validate().expect_err("no group is called roof");
    assert!(err.to_string().contains("outputs.percolates[1]"), "{err}");
    scene.outputs.percolates = Some(["top".into(), "top".into()]);
    let err = scene.validate().expect_err("the same group twice");
    assert!(err.to_string().contains("outputs.percolates"), "{err}");
    scene.outputs.percolates = Some(["bottom".into(), "top".into()]);
    scene.validate().expect("two groups of the scene");
    let (_, report, clusters) = with_clusters(scene);
    let percolation = clusters.percolates.expect("asked for");
    let joined: Vec<usize> = (0..clusters.clusters.len())
        .filter(|&k| {
            let g = &clusters.clusters[k].groups;
            g.iter().any(|n| n == "bottom") && g.iter().any(|n| n == "top")
        })
        .collect();
    assert_eq!(percolation.clusters, joined);
    assert_eq!(percolation.holds, !joined.is_empty());
    assert!(report.stages.iter().any(|s| s.name == "analysis.clusters"));
}

#[test]
fn clusters_are_computed_only_when_asked() {
    let report = granet::run(&Scene::default_scene()).expect("runs");
    assert!(report.rigid_clusters.is_none());
    assert!(report.stages.iter().all(|s| s.name != "analysis.clusters"));
}

/// Under every hypothesis (Theorem 5.1 holds), no interior disk is a rattler, and the
/// decomposition passes the independent checks.
#[test]
fn regular_scenes_have_no_rattlers() {
    for (side, seed) in [(4, 0), (5, 1), (6, 2), (7, 3)] {
        let scene =
            granet::unstable::checks::construct::regular_scene(side, side, 0.5, 0.05, seed, 1e5)
                .expect("a regular scene");
        let (scene, report, clusters) = with_clusters(scene);
        assert_eq!(report.theorem.as_ref().and_then(|t| t.holds), Some(true));
        assert!(
            clusters.rattlers.is_empty(),
            "side {side}: {:?}",
            clusters.rattlers
        );
        check_decomposition(&scene, &report, &clusters);
        let f = &clusters.floppy_modes;
        assert_eq!(f.numerical, Some(f.generic), "side {side}: {}", f.detail);
    }
}
