//! The picture of a network is decided once (`granet::plot::drawing`) and rendered as SVG here
//! (and with matplotlib in Python): one line per contact styled by its state, arrows, rattlers.

use granet::plot::{self, Answer, Dash, Mark, PlotOptions};
use granet::{Scene, ShearBox, State};

fn solved(rigid_clusters: bool) -> granet::Outcome {
    let mut scene = Scene::default_scene();
    scene.packing = ShearBox {
        nx: 8,
        ny: 8,
        ..ShearBox::default()
    }
    .packing();
    scene.outputs.rigid_clusters = rigid_clusters;
    granet::run_detailed(&scene).expect("the box solves")
}

fn answer_of(outcome: &granet::Outcome) -> (Vec<State>, Vec<f64>) {
    let contacts = outcome.report.contacts.as_ref().expect("contact rows");
    contacts.iter().map(|c| (c.state, c.reaction)).unzip()
}

#[test]
fn every_contact_is_one_line_styled_by_its_state() {
    let outcome = solved(false);
    let (states, reaction) = answer_of(&outcome);
    let answer = Answer {
        displacements: outcome.report.displacements.as_ref().unwrap(),
        states: &states,
        reaction: &reaction,
        clusters: None,
    };
    let options = PlotOptions::default();
    let d = plot::drawing(&outcome.built, Some(&answer), "box", &options);
    assert_eq!(d.segments.len(), outcome.built.graph.edges().len());
    assert_eq!(d.disks.len(), outcome.built.packing.len());
    let (thin, thick) = options.linewidths;
    let top = reaction
        .iter()
        .zip(&states)
        .filter(|(_, s)| **s == State::Solid)
        .map(|(r, _)| *r)
        .fold(0.0, f64::max);
    assert!(top > 0.0 && d.reaction_max == top);
    for (e, seg) in d.segments.iter().enumerate() {
        assert_eq!(seg.state, Some(states[e]));
        match states[e] {
            State::Solid => {
                let shade = seg.shade.expect("solid contacts have a shade");
                assert!((shade - reaction[e] / top).abs() < 1e-12);
                assert!((seg.width - (thin + (thick - thin) * shade)).abs() < 1e-12);
                assert_eq!(
                    (seg.dash, seg.colour.clone()),
                    (Dash::Solid, plot::viridis(shade))
                );
            }
            State::Broken => assert_eq!(seg.dash, Dash::Dashed),
            State::Undecided => assert_eq!(seg.dash, Dash::Dotted),
            State::Overlap | State::InGroup => assert_eq!(seg.dash, Dash::Solid),
        }
    }
    let (arrows, scale) = d.arrows.as_ref().expect("arrows by default");
    let longest = arrows.iter().map(|a| a[0].hypot(a[1])).fold(0.0, f64::max);
    assert!((longest - 2.0 * outcome.built.packing.mean_radius()).abs() < 1e-9);
    assert!(*scale > 0.0);
    let marks: Vec<Mark> = d.legend.iter().map(|l| l.mark).collect();
    assert_eq!(marks.iter().filter(|m| **m == Mark::Disk).count(), 4);
    assert!(marks.contains(&Mark::Arrow));

    let svg = plot::svg(&d);
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let lines = svg.matches("<line").count();
    assert_eq!(lines, d.segments.len() + arrows.len());
    assert_eq!(
        svg.matches("stroke-dasharray=\"3,3\"").count(),
        states.iter().filter(|s| **s == State::Broken).count()
    );
    assert!(svg.contains("<title>box</title>"));
}

#[test]
fn clusters_colour_the_solid_contacts_and_ring_the_rattlers() {
    let outcome = solved(true);
    let clusters = outcome
        .report
        .rigid_clusters
        .as_ref()
        .expect("clusters asked for");
    let (states, reaction) = answer_of(&outcome);
    let answer = Answer {
        displacements: outcome.report.displacements.as_ref().unwrap(),
        states: &states,
        reaction: &reaction,
        clusters: Some(clusters),
    };
    let d = plot::drawing(
        &outcome.built,
        Some(&answer),
        "box",
        &PlotOptions::default(),
    );
    for (e, seg) in d.segments.iter().enumerate() {
        if let Some(k) = clusters.contact_cluster[e] {
            assert_eq!(seg.cluster, Some(k));
            assert_eq!(
                seg.colour,
                plot::CLUSTER_PALETTE[k % plot::CLUSTER_PALETTE.len()]
            );
        }
    }
    assert_eq!(d.rattlers, clusters.rattlers);
    let label = format!("solid, {} rigid clusters", clusters.clusters.len());
    assert!(d.legend.iter().any(|l| l.label == label));
    // Without the option the same answer is coloured by reaction.
    let by_reaction = PlotOptions {
        clusters: false,
        arrows: false,
        ..PlotOptions::default()
    };
    let d = plot::drawing(&outcome.built, Some(&answer), "box", &by_reaction);
    assert!(d.segments.iter().all(|s| s.cluster.is_none()) && d.rattlers.is_empty());
    assert!(d.arrows.is_none());
}

#[test]
fn an_unsolved_network_is_drawn_plain() {
    let outcome = solved(false);
    let d = plot::drawing(&outcome.built, None, "x", &PlotOptions::default());
    assert!(d
        .segments
        .iter()
        .all(|s| s.state.is_none() && s.dash == Dash::Solid));
    assert!(d.arrows.is_none() && d.reaction_max == 0.0);
    assert_eq!(plot::svg(&d).matches("<line").count(), d.segments.len());
}

#[test]
fn viridis_runs_from_purple_to_yellow() {
    assert_eq!(plot::viridis(0.0), "#440154");
    assert_eq!(plot::viridis(1.0), "#fde725");
    assert_eq!(plot::viridis(f64::NAN), "#440154");
    assert_eq!(plot::viridis(2.0), "#fde725");
}
