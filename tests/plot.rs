//! The picture of a network is decided once (`granet::plot::drawing`) and rendered as SVG here
//! (and with matplotlib in Python): one line per contact styled by its state, arrows when
//! asked, rattlers, the legend, the colour bar on a linear or log scale, the title with the
//! counts, and everything inside the canvas.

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

/// Whether contact `e` joins two particles of the same boundary group.
fn wall(outcome: &granet::Outcome, e: usize) -> bool {
    let [i, j] = outcome.built.graph.edges()[e];
    let g = &outcome.built.boundary.group_of;
    g[i].is_some() && g[i] == g[j]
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
    let options = PlotOptions {
        arrows: true,
        ..PlotOptions::default()
    };
    let d = plot::drawing(&outcome.built, Some(&answer), "box", &options);
    assert_eq!(d.segments.len(), outcome.built.graph.edges().len());
    assert_eq!(d.disks.len(), outcome.built.packing.len());
    let (thin, thick) = options.linewidths;
    let top = (0..states.len())
        .filter(|&e| states[e] == State::Solid && !wall(&outcome, e))
        .map(|e| reaction[e])
        .fold(0.0, f64::max);
    assert!(top > 0.0 && d.reaction_max == top);
    let walls = (0..states.len()).filter(|&e| wall(&outcome, e)).count();
    assert!(walls > 0);
    for (e, seg) in d.segments.iter().enumerate() {
        assert_eq!(seg.state, Some(states[e]));
        assert_eq!(seg.wall, wall(&outcome, e));
        if seg.wall {
            assert_eq!((seg.colour.as_str(), seg.shade), (plot::WALL_COLOUR, None));
            continue;
        }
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
    let (arrows, scale) = d.arrows.as_ref().expect("arrows asked for");
    let longest = arrows.iter().map(|a| a[0].hypot(a[1])).fold(0.0, f64::max);
    assert!((longest - 2.0 * outcome.built.packing.mean_radius()).abs() < 1e-9);
    assert!(*scale > 0.0);
    let marks: Vec<Mark> = d.legend.iter().map(|l| l.mark).collect();
    assert_eq!(marks.iter().filter(|m| **m == Mark::Disk).count(), 4);
    assert!(marks.contains(&Mark::Arrow));

    let svg = plot::svg(&d);
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    // Contacts are the round-capped lines; the legend's broken entry is dashed too.
    assert_eq!(
        svg.matches("stroke-linecap=\"round\"").count(),
        d.segments.len()
    );
    let broken = (0..states.len())
        .filter(|&e| states[e] == State::Broken && !wall(&outcome, e))
        .count();
    assert_eq!(svg.matches("stroke-dasharray=\"3,3\"").count(), broken + 1);
    assert!(svg.contains(&format!("<title>{}</title>", d.title)));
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
        if seg.wall {
            continue;
        }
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
    assert!(d.arrows.is_none() && d.reaction_max == 0.0 && d.colour_bar.is_none());
    assert_eq!(
        d.title,
        format!("x · 64 particles, {} contacts", d.segments.len())
    );
    assert_eq!(
        plot::svg(&d).matches("stroke-linecap=\"round\"").count(),
        d.segments.len()
    );
}

#[test]
fn viridis_runs_from_purple_to_yellow() {
    assert_eq!(plot::viridis(0.0), "#440154");
    assert_eq!(plot::viridis(1.0), "#fde725");
    assert_eq!(plot::viridis(f64::NAN), "#440154");
    assert_eq!(plot::viridis(2.0), "#fde725");
}

#[test]
fn the_default_picture_has_a_legend_a_colour_bar_a_counted_title_and_no_arrows() {
    let outcome = solved(false);
    let d = plot::drawing_of(&outcome, &PlotOptions::default());
    assert!(d.arrows.is_none());
    let labels: Vec<&str> = d.legend.iter().map(|l| l.label.as_str()).collect();
    for wanted in ["bottom", "top", "solid", "broken", "wall contact"] {
        assert!(labels.contains(&wanted), "{wanted} missing from {labels:?}");
    }
    assert!(
        !labels.contains(&"undecided"),
        "no contact is undecided: {labels:?}"
    );
    let s = outcome.report.states.unwrap();
    let title = format!(
        "shear-box: optimal · 64 particles, {} contacts: {} solid, {} broken, {} within a wall",
        outcome.report.edges, s.solid, s.broken, s.in_group
    );
    assert_eq!(d.title, title);
    let bar = d.colour_bar.as_ref().expect("coloured by reaction");
    assert!(!bar.log && bar.low == 0.0 && bar.high == d.reaction_max);
    let positions: Vec<f64> = bar.ticks.iter().map(|t| t.0).collect();
    assert_eq!(positions, [0.0, 0.25, 0.5, 0.75, 1.0]);
    let svg = plot::svg(&d);
    assert!(svg.contains("linearGradient") && svg.contains(">broken</text>"));
    // Coloured by rigid cluster, there is no reaction scale to show.
    let outcome = solved(true);
    assert!(plot::drawing_of(&outcome, &PlotOptions::default())
        .colour_bar
        .is_none());
}

#[test]
fn a_log_scale_keeps_one_tiny_reaction_from_stretching_it() {
    let outcome = solved(false);
    let (states, mut reaction) = answer_of(&outcome);
    let u = outcome.report.displacements.as_ref().unwrap();
    let log = PlotOptions {
        log_force: true,
        ..PlotOptions::default()
    };
    // Unchanged, the scale starts at the smallest reaction or the floor, whichever is higher.
    let d = plot::drawing_of(&outcome, &log);
    let bar = d.colour_bar.as_ref().unwrap();
    let smallest = (0..states.len())
        .filter(|&e| states[e] == State::Solid && !wall(&outcome, e) && reaction[e] > 0.0)
        .map(|e| reaction[e])
        .fold(f64::MAX, f64::min);
    let floor = bar.high * 10f64.powf(-plot::LOG_DECADES);
    assert_eq!(bar.low, smallest.max(floor));
    let scaled: Vec<usize> = (0..states.len())
        .filter(|&e| states[e] == State::Solid && !wall(&outcome, e) && reaction[e] > 0.0)
        .collect();
    let tiny = scaled[0];
    let top = scaled.iter().map(|&e| reaction[e]).fold(0.0, f64::max);
    reaction[tiny] = top * 1e-30;
    let answer = Answer {
        displacements: u,
        states: &states,
        reaction: &reaction,
        clusters: None,
    };
    let d = plot::drawing(&outcome.built, Some(&answer), "box", &log);
    let bar = d.colour_bar.as_ref().unwrap();
    assert!(bar.log && bar.high == top);
    // The tiny reaction is below the floor, so the scale stops at the floor.
    let floor = top * 10f64.powf(-plot::LOG_DECADES);
    assert_eq!(bar.low, floor);
    assert_eq!(d.segments[tiny].shade, Some(0.0));
    for &e in &scaled[1..] {
        let want = ((reaction[e] / bar.low).ln() / (top / bar.low).ln()).clamp(0.0, 1.0);
        let shade = d.segments[e].shade.unwrap();
        assert!((shade - want).abs() < 1e-12, "{shade} against {want}");
    }
    let positions: Vec<f64> = bar.ticks.iter().map(|t| t.0).collect();
    assert!(positions.len() >= 2 && positions.windows(2).all(|w| w[0] < w[1]));
    assert!(positions.iter().all(|t| (0.0..=1.0).contains(t)));
    // On the linear scale the same tiny contact is at the bottom and the rest keep r / top.
    let d = plot::drawing(
        &outcome.built,
        Some(&answer),
        "box",
        &PlotOptions::default(),
    );
    for &e in &scaled {
        let shade = d.segments[e].shade.unwrap();
        assert!((shade - reaction[e] / top).abs() < 1e-12);
    }
}

/// One SVG element: its name, its attributes and the text after it.
type Element = (String, Vec<(String, String)>, String);

/// Every element of `svg`, in order.
fn elements(svg: &str) -> Vec<Element> {
    let mut out = Vec::new();
    for chunk in svg.split('<').skip(1) {
        if chunk.starts_with('/') || chunk.starts_with('?') {
            continue;
        }
        let (tag, rest) = chunk.split_once('>').unwrap_or((chunk, ""));
        let name: String = tag.chars().take_while(|c| c.is_alphanumeric()).collect();
        let mut attributes = Vec::new();
        let mut body = &tag[name.len()..];
        while let Some((key, after)) = body.split_once("=\"") {
            let (value, next) = after.split_once('"').expect("a closed attribute");
            attributes.push((key.trim().to_string(), value.to_string()));
            body = next;
        }
        out.push((name, attributes, rest.to_string()));
    }
    out
}

#[test]
fn every_primitive_and_label_stays_inside_the_canvas() {
    let mut outcome = solved(false);
    outcome.built.boundary.groups[0].name =
        "a bottom wall with a name far too long for any legend cell".into();
    let options = PlotOptions {
        arrows: true,
        arrow_scale: Some(1e6),
        log_force: true,
        ..PlotOptions::default()
    };
    let d = plot::drawing_of(&outcome, &options);
    let [xmin, xmax, ymin, ymax] = d.bounds;
    let (arrows, _) = d.arrows.as_ref().unwrap();
    for ((c, _, _), a) in d.disks.iter().zip(arrows) {
        let tip = [c[0] + a[0], c[1] + a[1]];
        assert!((xmin..=xmax).contains(&tip[0]) && (ymin..=ymax).contains(&tip[1]));
    }
    let svg = plot::svg(&d);
    let all = elements(&svg);
    let number = |attrs: &[(String, String)], key: &str| -> f64 {
        attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.parse().expect("a number"))
            .unwrap_or(0.0)
    };
    let root = &all[0].1;
    let (width, height) = (number(root, "width"), number(root, "height"));
    let inside = |x: f64, y: f64, what: &str| {
        assert!(
            (-0.01..=width + 0.01).contains(&x) && (-0.01..=height + 0.01).contains(&y),
            "{what} at ({x}, {y}) leaves the {width} × {height} canvas"
        );
    };
    let mut texts = 0;
    for (name, attrs, text) in &all {
        let n = |k: &str| number(attrs, k);
        match name.as_str() {
            "line" => {
                inside(n("x1"), n("y1"), "a line");
                inside(n("x2"), n("y2"), "a line");
            }
            "circle" => {
                inside(n("cx") - n("r"), n("cy") - n("r"), "a circle");
                inside(n("cx") + n("r"), n("cy") + n("r"), "a circle");
            }
            "rect" if attrs.iter().all(|(k, _)| k != "x") => {}
            "rect" => inside(n("x") + n("width"), n("y") + n("height"), "a rect"),
            "path" => {
                let d = &attrs.iter().find(|(k, _)| k == "d").unwrap().1;
                let values: Vec<f64> = d.split(' ').filter_map(|w| w.parse().ok()).collect();
                for p in values.chunks(2) {
                    inside(p[0], p[1], "an arrow head");
                }
            }
            "text" => {
                texts += 1;
                let size = n("font-size");
                let chars = text.trim_end_matches("</text>").chars().count() as f64;
                let span = 0.62 * size * chars;
                let (left, right) = if attrs
                    .iter()
                    .any(|(k, v)| k == "text-anchor" && v == "middle")
                {
                    (n("x") - span / 2.0, n("x") + span / 2.0)
                } else {
                    (n("x"), n("x") + span)
                };
                inside(left, n("y") - size, text);
                inside(right, n("y"), text);
            }
            _ => {}
        }
    }
    assert!(texts >= d.legend.len() + 1 + d.colour_bar.as_ref().unwrap().ticks.len());
    assert!(!svg.contains("far too long for any legend cell") && svg.contains("…</text>"));
}
