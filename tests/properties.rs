//! Properties of the paper on random scenes from `granet::strategies` (feature `proptest`):
//! Prop. 4.3, Prop. 4.4 by two independent routes, Theorem 5.1, the corrected order-parameter
//! bound, a KKT certificate for every solve, the invariances, that every drop-one strategy
//! breaks what its profile says and nothing else, and that campaigns are reproducible and
//! their counterexamples replay. Case counts are modest so the file runs in debug builds.
#![cfg(feature = "proptest")]

mod common;

use std::collections::BTreeMap;

use common::*;
use granet::fuzz::{self, FuzzSettings};
use granet::scene::{Delta, QpForm, Solver};
use granet::strategies::{self, HYPOTHESES};
use granet::unstable::checks::rigidity;
use granet::{Built, Scene};
use proptest::prelude::*;

/// Regular scenes small enough for debug builds, d large (in spacings).
fn regular() -> impl Strategy<Value = Scene> {
    strategies::regular_scenes(6, 1e4..=1e7)
}

fn with_contacts(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.outputs.contacts = true;
    s.outputs.theorem = true;
    s.solve.tolerance = 1e-10;
    s
}

/// The hypotheses report of a scene, by name.
fn hypotheses(scene: &Scene) -> BTreeMap<String, Option<bool>> {
    let built = Built::new(scene).expect("strategy scenes build");
    granet::unstable::checks::hypotheses(&built, scene)
        .iter()
        .map(|(k, c)| (k.word().to_string(), c.holds))
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Prop. 4.3: a regular triangulation has rank R = 2n — the check and an independent
    /// numerical rank of R agree.
    #[test]
    fn prop_4_3_regular_means_full_rank(scene in regular()) {
        let h = hypotheses(&scene);
        for name in HYPOTHESES {
            prop_assert_eq!(h[name], Some(true), "{}", name);
        }
        let built = Built::new(&scene).unwrap();
        let problem = built.assemble(&scene);
        // An independent route: the singular values of the dense R.
        let mut r = nalgebra::DMatrix::<f64>::zeros(problem.rows.len(), problem.unknowns());
        for (i, j, v) in problem.r_triplets() {
            r[(i, j)] += v;
        }
        let sv = r.singular_values();
        let max = sv.iter().copied().fold(0.0, f64::max);
        let rank = sv.iter().filter(|&&x| x > 1e-9 * max).count();
        prop_assert_eq!(rank, problem.unknowns());
        prop_assert!(rigidity::numerical_rank(&problem).expect("rank computed").full);
    }

    /// Prop. 4.4: the minimizer is unique. Independent routes — clarabel on the lifted
    /// form, clarabel on the reduced form, and the certified route's projection — give the
    /// same displacements and states. Clarabel is named (the default `auto` would answer both
    /// forms with granet's interior point) and runs at 1e-12: at 1e-10 granet's interior point
    /// missed the exact displacements by 4.7e-6 of the wall scale on a box with d = 3.7e5 (a
    /// nearly linear program; the saved case in `properties.proptest-regressions`). Over 400
    /// cases at 1e-12 the largest miss was 9.6e-9 (lifted) and 1.9e-10 (reduced).
    #[test]
    fn prop_4_4_two_routes_agree(scene in regular()) {
        let mut base = with_contacts(&scene);
        base.solve.solver = Solver::Clarabel;
        base.solve.exact = false;
        base.solve.tolerance = 1e-12;
        let mut reduced = base.clone();
        reduced.solve.form = QpForm::Reduced;
        let mut exact = base.clone();
        exact.solve.exact = true;
        let (a, b, c) = (solve(&base), solve(&reduced), solve(&exact));
        prop_assert_eq!(a.report.unique, Some(true));
        let s = wall_scale(&a);
        for (other, what) in [(&b, "reduced"), (&c, "exact")] {
            let du = max_diff2(&u_of(&a.report), &u_of(&other.report));
            prop_assert!(du <= 1e-6 * s, "{}: displacements differ by {:e} (scale {:e})", what, du, s);
            assert_states_compatible(&states_of(&a.report), &states_of(&other.report), what);
        }
    }

    /// Theorem 5.1 and the corrected bound ρ(i, ∞) >= (N - N_b)/E under every hypothesis, and
    /// a verified certificate for every solve (the certified route).
    #[test]
    fn theorem_5_1_rho_bound_and_certificate(scene in regular()) {
        let v = fuzz::evaluate(&scene);
        prop_assert_eq!(v.status.as_str(), "optimal");
        prop_assert!(v.certificate, "no verified KKT certificate: {:?}", v);
        prop_assert_eq!(v.theorem, Some(true), "{:?}", v);
        let rho = v.rho.expect("solved");
        prop_assert!(rho >= v.rho_bound, "rho {} < (N - N_b)/E = {}", rho, v.rho_bound);
        prop_assert!(v.failed.is_empty(), "{:?}", v.failed);
    }

    /// Every clarabel solve satisfies the KKT conditions, checked independently of granet from
    /// positions, edges, displacements and reactions only.
    #[test]
    fn every_solve_satisfies_kkt(scene in regular()) {
        assert_kkt(&solve(&with_contacts(&scene)), 1e-7);
    }

    /// Invariances: translating the scene leaves u unchanged, relabelling the particles
    /// relabels u, scaling every length by 2 scales u by 2. The answers compared are the exact
    /// mode's (z is unique and verified to rounding, so they agree to 1e-9 of the wall scale).
    /// Interior-point answers at a tolerance τ are only determined to about √τ of the wall
    /// scale on these degenerate problems (without strict complementarity the distance to the
    /// optimum goes as the square root of the gap): relabelling alone, through the rounding of
    /// another elimination order, moved one such answer at τ = 1e-10 by 8e-6 of the wall
    /// scale once its gap no longer overshot τ by decades (`ipm`, "The target's floor").
    #[test]
    fn invariances(scene in regular(), shift in (-64i32..=64, -64i32..=64), perm_seed in any::<u64>()) {
        let mut base = with_contacts(&scene);
        base.solve.exact = true;
        let n = base.packing.particles.as_ref().unwrap().len();
        // A δ list, so that relabelling can carry it along.
        let built = Built::new(&base).unwrap();
        base.model.delta = Delta::List(built.delta.clone());
        let a = solve(&base);
        let certificate = &a.report.solver.as_ref().expect("solved").certificate;
        prop_assert!(certificate.verified, "not verified: {certificate:?}");
        let s = wall_scale(&a);
        // Translation by a short dyadic vector (exact in floating point).
        let v = [f64::from(shift.0) / 8.0, f64::from(shift.1) / 8.0];
        let mut moved = base.clone();
        for p in moved.packing.particles.as_mut().unwrap() {
            p[0] += v[0];
            p[1] += v[1];
        }
        for g in &mut moved.groups {
            g.about = g.about.map(|c| [c[0] + v[0], c[1] + v[1]]);
        }
        let b = solve(&moved);
        prop_assert!(max_diff2(&u_of(&a.report), &u_of(&b.report)) <= 1e-9 * s, "translation");
        // Relabelling.
        let mut perm: Vec<usize> = (0..n).collect();
        let mut x = perm_seed | 1;
        for i in (1..n).rev() {
            x ^= x << 13; x ^= x >> 7; x ^= x << 17;
            perm.swap(i, (x % (i as u64 + 1)) as usize);
        }
        let c = solve(&relabel(&base, &perm));
        let uc = u_of(&c.report);
        let ua = u_of(&a.report);
        let back: Vec<[f64; 2]> = (0..n).map(|i| uc[perm[i]]).collect();
        prop_assert!(max_diff2(&ua, &back) <= 1e-9 * s, "relabelling");
        // Scaling every length (positions, radii, wall motions, d) by 2.
        let mut big = base.clone();
        for p in big.packing.particles.as_mut().unwrap() {
            for x in p.iter_mut() { *x *= 2.0; }
        }
        for g in &mut big.groups {
            g.translate = [2.0 * g.translate[0], 2.0 * g.translate[1]];
            g.about = g.about.map(|c| [2.0 * c[0], 2.0 * c[1]]);
        }
        big.model.d *= 2.0;
        let d = solve(&big);
        let half: Vec<[f64; 2]> = u_of(&d.report).iter().map(|u| [u[0] / 2.0, u[1] / 2.0]).collect();
        prop_assert!(max_diff2(&ua, &half) <= 1e-9 * s, "scaling");
    }
}

/// `scene` with particle `i` renamed `perm[i]` (edges, groups and the δ list carried along).
fn relabel(scene: &Scene, perm: &[usize]) -> Scene {
    let mut s = scene.clone();
    let old = scene.packing.particles.as_ref().unwrap();
    let mut new = vec![[0.0; 3]; old.len()];
    for (i, p) in old.iter().enumerate() {
        new[perm[i]] = *p;
    }
    s.packing.particles = Some(new);
    for g in &mut s.groups {
        for id in g.particles.as_mut().unwrap().iter_mut() {
            *id = perm[*id];
        }
    }
    let mut edges: Vec<[usize; 2]> = scene
        .contacts
        .edges
        .clone()
        .unwrap()
        .into_iter()
        .map(|e| [e[0].min(e[1]), e[0].max(e[1])])
        .collect();
    edges.sort_unstable();
    let Delta::List(delta) = &scene.model.delta else {
        panic!("a δ list")
    };
    let mut mapped: Vec<([usize; 2], f64)> = edges
        .iter()
        .zip(delta)
        .map(|(&[i, j], &x)| ([perm[i].min(perm[j]), perm[i].max(perm[j])], x))
        .collect();
    mapped.sort_by_key(|m| m.0);
    s.contacts.edges = Some(mapped.iter().map(|m| m.0).collect());
    s.model.delta = Delta::List(mapped.iter().map(|m| m.1).collect());
    s
}

/// Each drop-one strategy makes exactly the hypotheses of its profile false, leaves exactly
/// its undecided ones undecided, and every other hypothesis holds.
#[test]
fn drop_one_strategies_break_what_their_profile_says() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    for name in HYPOTHESES {
        let strategy = strategies::dropping(name, 6, 1e4..=1e7).expect("known name");
        let profile = strategies::profile(name).expect("known name");
        assert_eq!(profile.fails[0], name);
        let mut runner = TestRunner::deterministic();
        for case in 0..16 {
            let scene = strategy.new_tree(&mut runner).expect("a scene").current();
            let h = hypotheses(&scene);
            for other in HYPOTHESES {
                let expected = if profile.fails.contains(&other) {
                    Some(false)
                } else if profile.undecided.contains(&other) {
                    None
                } else {
                    Some(true)
                };
                assert_eq!(
                    h[other], expected,
                    "dropping {name}, case {case}: {other}; scene {:?}",
                    scene.name
                );
            }
        }
    }
}

#[test]
fn unknown_drop_names_are_rejected() {
    assert!(strategies::dropping("a2", 6, 1.0..=1.0).is_none());
    assert!(strategies::profile("a2").is_none());
    let settings = FuzzSettings {
        drop: Some("a2".into()),
        ..FuzzSettings::default()
    };
    let err = settings.validate().unwrap_err().to_string();
    assert!(err.contains("generic_prestress"), "{err}");
}

/// The same seed gives the same campaign, whatever the number of threads; another seed gives
/// other scenes.
#[test]
fn campaigns_are_reproducible() {
    let settings = FuzzSettings {
        cases: 12,
        seed: 7,
        max_side: 5,
        d_probes: 2,
        threads: 2,
        ..FuzzSettings::default()
    };
    let strip = |c: &mut fuzz::Campaign| {
        c.seconds = 0.0;
        c.threads = 0;
    };
    let mut a = fuzz::campaign(&settings, None).unwrap();
    let mut b = fuzz::campaign(
        &FuzzSettings {
            threads: 1,
            ..settings.clone()
        },
        None,
    )
    .unwrap();
    strip(&mut a);
    strip(&mut b);
    assert_eq!(a, b);
    let scenes = |seed| -> Vec<Scene> {
        let s = FuzzSettings {
            seed,
            ..settings.clone()
        };
        (0..4).map(|i| fuzz::case_scene(&s, i).unwrap()).collect()
    };
    assert_eq!(scenes(7), scenes(7));
    assert_ne!(scenes(7), scenes(8));
    // Under every hypothesis nothing fails on these scenes.
    assert_eq!(a.conclusion_failures, 0, "{}", a.summary());
    assert_eq!(a.errors + a.solver_failures, 0, "{}", a.summary());
    assert!(a.hypotheses.values().all(|t| t.failed == 0));
}

/// Dropping the generic pre-stress breaks the theorem on the uniform-δ perfect lattice (and
/// leaves some answers there uncertified: the lattice's collinear contacts carry multipliers
/// without bound and others of 1e-10); the failures are shrunk, written, and
/// `Scene::from_file` + `run` replays each one.
#[test]
fn counterexamples_are_shrunk_and_replay() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz-replay");
    let _ = std::fs::remove_dir_all(&dir);
    let settings = FuzzSettings {
        cases: 10,
        seed: 1,
        drop: Some("generic_prestress".into()),
        out: Some(dir.clone()),
        max_side: 6,
        max_counterexamples: 2,
        d_probes: 0,
        ..FuzzSettings::default()
    };
    let c = fuzz::campaign(&settings, None).unwrap();
    assert_eq!(c.hypotheses["generic_prestress"].failed, 10);
    assert!(c.theorem_failures > 0, "{}", c.summary());
    assert_eq!(c.counterexamples.len(), 2);
    for ce in &c.counterexamples {
        assert!(ce.particles <= ce.original_particles);
        let path = ce.scene.as_ref().expect("written");
        let scene = Scene::from_file(path).expect("the counterexample parses");
        let report = granet::run(&scene).expect("it runs");
        assert_eq!(report.particles, ce.particles);
        let certificate = &report.solver.as_ref().unwrap().certificate;
        let theorem = report.theorem.as_ref().and_then(|t| t.holds);
        for failure in &ce.failed {
            match failure.as_str() {
                "theorem_5_1" => assert_eq!(theorem, Some(false), "{path}: {failure}"),
                "solver" => assert!(!certificate.verified, "{path}: {failure}"),
                _ => {}
            }
        }
        assert!(
            ce.failed
                .iter()
                .any(|f| f == "theorem_5_1" || f == "solver"),
            "{path}: {:?}",
            ce.failed
        );
    }
}

/// The cargo-fuzz target's property (`granet::fuzz::scene_bytes`) on its seed corpus, on stable:
/// every file parses, builds and, when small, runs.
#[test]
fn fuzz_corpus_replays_without_panics() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/scene_parser");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("the seed corpus is committed") {
        let path = entry.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        assert!(
            fuzz::scene_bytes(&bytes) >= 2,
            "{} does not build",
            path.display()
        );
        n += 1;
    }
    assert!(n >= 3);
}

const SCENE_BYTES: &[u8] = b"0123456789.-+eE[]{},=\"' \n#abcdefinrstuxy_";

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Bad input never panics: the default scene and a regular scene with a few bytes replaced
    /// by scene-file characters, as TOML and as JSON.
    #[test]
    fn mutated_scene_files_never_panic(
        which in any::<bool>(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<prop::sample::Index>()), 1..6),
    ) {
        let base = if which {
            granet::scene::DEFAULT_SCENE.to_string()
        } else {
            granet::unstable::checks::construct::regular_scene(4, 3, 0.5, 0.05, 1, 1e4).unwrap().to_toml_string()
        };
        let mut bytes = base.into_bytes();
        for (at, by) in edits {
            let k = at.index(bytes.len());
            bytes[k] = SCENE_BYTES[by.index(SCENE_BYTES.len())];
        }
        fuzz::scene_bytes(&bytes);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// The Python strategies' family (hex shear boxes): every solve is optimal and satisfies
    /// the KKT conditions, checked independently.
    #[test]
    fn hex_shear_boxes_solve(scene in strategies::hex_scenes(3, 6, 0.1, 1e2..=1e8)) {
        assert_kkt(&solve(&with_contacts(&scene)), 1e-6);
    }
}

/// The rigid clusters of a scene's solution: its Theorem 5.1 violations and its rattlers.
fn violations_and_rattlers(scene: &Scene) -> Option<(Vec<usize>, Vec<usize>)> {
    let mut s = scene.clone();
    s.outputs.rigid_clusters = true;
    s.outputs.theorem = true;
    let report = granet::run(&s).ok()?;
    let clusters = report.rigid_clusters?;
    Some((report.theorem?.violations, clusters.rattlers))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// The clusters and Theorem 5.1: under every hypothesis no interior disk is a rattler.
    #[test]
    fn regular_scenes_have_no_rattlers(scene in regular()) {
        let (violations, rattlers) = violations_and_rattlers(&scene).expect("solved");
        prop_assert!(violations.is_empty());
        prop_assert!(rattlers.is_empty(), "rattlers {:?}", rattlers);
    }

    /// Wherever Theorem 5.1 fails, the disks that break it are rattlers (the first ones the
    /// peeling finds), whichever hypothesis was dropped. A scene the solver does not solve
    /// (some Fig. 3c triangles with `d` near 1e6: the interior point's multipliers run off and
    /// clarabel fails) says so in its status and message, and has no verdict to test.
    #[test]
    fn violations_are_rattlers(
        scene in strategies::dropping("boundary_adjacency", 6, 1e4..=1e7).expect("known")
            .prop_union(strategies::dropping("anchored", 6, 1e4..=1e7).expect("known"))
            .or(strategies::dropping("full_rank", 6, 1e4..=1e7).expect("known")),
    ) {
        let report = granet::run(&scene).expect("a valid scene");
        if report.status != granet::solver::Status::Optimal {
            prop_assert!(report.message.is_some(), "{:?} without a message", report.status);
            return Ok(());
        }
        let (violations, rattlers) = violations_and_rattlers(&scene).expect("solved");
        for v in &violations {
            prop_assert!(rattlers.contains(v), "violation {} is not a rattler: {:?}", v, rattlers);
        }
    }
}
