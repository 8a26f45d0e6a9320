//! The reference scenes of `tests/data/reference` (three dilatant shear boxes, results from an
//! independent scipy + clarabel route at tolerance 1e-10; see its README): displacements and
//! elongations within 1e-7 of the wall-motion scale, no contradicted decided state, and at
//! least as many contacts decided as the reference.

mod common;

use granet::State;

use common::*;

/// The reference's own scale: the largest component of a group translation (max of γ, lift).
fn translate_scale(scene: &granet::Scene) -> f64 {
    scene
        .groups
        .iter()
        .flat_map(|g| g.translate)
        .fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// Runs one reference scene and compares it with its result file.
fn check_reference(wanted: &str) {
    let (name, mut scene, result) = reference_scenes()
        .into_iter()
        .find(|s| s.0 == wanted)
        .expect("a reference scene of that name");
    {
        scene.solve.tolerance = 1e-10;
        let out = solve(&scene);
        assert_kkt(&out, 1e-7);
        let report = &out.report;
        assert_eq!(result["status"], "optimal", "{name}: reference status");
        let s = translate_scale(&scene);
        assert!(s > 0.0);

        let want_u: Vec<[f64; 2]> = result["displacements"]
            .as_array()
            .expect("displacements")
            .iter()
            .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
            .collect();
        let du = max_diff2(&u_of(report), &want_u);
        assert!(
            du <= 1e-7 * s,
            "{name}: displacements differ by {du:e} (scale {s})"
        );

        let want = result["contacts"].as_array().expect("contacts");
        let got = report.contacts.as_ref().expect("contacts");
        assert_eq!(got.len(), want.len(), "{name}: contact count");
        let (mut ours, mut theirs) = (0, 0);
        for (e, (g, w)) in got.iter().zip(want).enumerate() {
            assert_eq!(
                (g.i as u64, g.j as u64),
                (w["i"].as_u64().unwrap(), w["j"].as_u64().unwrap()),
                "{name}: contact {e} is a different edge"
            );
            let t = w["elongation"].as_f64().unwrap();
            assert!(
                (g.elongation - t).abs() <= 1e-7 * s,
                "{name}: contact {e} ({}, {}) elongation {:e}, reference {t:e}",
                g.i,
                g.j,
                g.elongation
            );
            let state = common::state(w["state"].as_str().unwrap());
            if state != State::Undecided {
                theirs += 1;
                // The reference calls a contact within one wall group solid.
                let alike =
                    g.state == state || (g.state == State::InGroup && state == State::Solid);
                assert!(
                    alike || g.state == State::Undecided,
                    "{name}: contact {e} ({}, {}) is {} here, {state} in the reference \
                     (θ = {:e}, margin {})",
                    g.i,
                    g.j,
                    g.state,
                    g.elongation,
                    g.margin
                );
            }
            if g.state != State::Undecided {
                ours += 1;
            }
        }
        assert!(
            ours >= theirs,
            "{name}: {ours} contacts decided here, {theirs} in the reference"
        );
        eprintln!(
            "{name}: |Δu| = {:.1e} scales, decided {ours} (reference {theirs})",
            du / s
        );
    }
}

#[test]
fn ref_box_small() {
    check_reference("ref-box-small");
}

/// The top wall also turns (α = 0.003 about its centre).
#[test]
fn ref_box_rotated() {
    check_reference("ref-box-rotated");
}

/// d = 1e9: the LP-like regime.
#[test]
fn ref_box_bigd() {
    check_reference("ref-box-bigd");
}

/// The reference files are read and cover every contact.
#[test]
fn reference_files_load() {
    let scenes = reference_scenes();
    assert_eq!(scenes.len(), 3);
    for (name, scene, result) in &scenes {
        let built = granet::Built::new(scene).unwrap_or_else(|e| panic!("{name}: {e}"));
        let contacts = result["contacts"].as_array().expect("contacts");
        assert_eq!(contacts.len(), built.graph.edge_count(), "{name}");
    }
}
