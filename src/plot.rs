//! The picture of a network, defined once: [`drawing`] decides what is drawn and how (disks in
//! their group's colour, solid contacts as lines whose width and colour follow the reaction or
//! the rigid cluster, broken contacts dashed, undecided dotted, rattlers ringed, displacement
//! arrows), and two renderers draw it: [`svg`] here, and matplotlib in Python's `granet.plot`.

use std::fmt::Write as _;

use crate::analysis::State;
use crate::build::Built;
use crate::clusters::RigidClusters;
use crate::error::{Error, Result};

/// The boundary groups' colours, cycled (matplotlib's `tab10`).
pub const GROUP_PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// The rigid clusters' colours, largest cluster first, cycled (matplotlib's `tab20`).
pub const CLUSTER_PALETTE: [&str; 20] = [
    "#1f77b4", "#aec7e8", "#ff7f0e", "#ffbb78", "#2ca02c", "#98df8a", "#d62728", "#ff9896",
    "#9467bd", "#c5b0d5", "#8c564b", "#c49c94", "#e377c2", "#f7b6d2", "#7f7f7f", "#c7c7c7",
    "#bcbd22", "#dbdb8d", "#17becf", "#9edae5",
];

/// The reaction colour map (viridis at eight stops, interpolated).
const VIRIDIS: [[u8; 3]; 8] = [
    [68, 1, 84],
    [70, 50, 127],
    [54, 92, 141],
    [39, 127, 142],
    [31, 161, 135],
    [74, 194, 109],
    [159, 218, 58],
    [253, 231, 37],
];

/// Interior disks' fill.
pub const INTERIOR_COLOUR: &str = "#d9d9d9";
/// Broken contacts and contacts of an unsolved scene.
pub const BROKEN_COLOUR: &str = "#595959";
/// Undecided and overlapping contacts, rattler rings and displacement arrows.
pub const ALERT_COLOUR: &str = "#d62728";

/// What to draw, shared by both renderers.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotOptions {
    /// Colour solid contacts by rigid cluster (when the result has them) instead of reaction.
    pub clusters: bool,
    /// Draw the displacements as arrows.
    pub arrows: bool,
    /// The factor from displacement to arrow length; `None`: the largest arrow is two mean
    /// radii long.
    pub arrow_scale: Option<f64>,
    /// Line widths of the weakest and the strongest solid contact.
    pub linewidths: (f64, f64),
}

impl Default for PlotOptions {
    fn default() -> Self {
        PlotOptions {
            clusters: true,
            arrows: true,
            arrow_scale: None,
            linewidths: (0.6, 5.0),
        }
    }
}

/// The answer a drawing shows, per contact in edge order.
pub struct Answer<'a> {
    /// Displacements per particle.
    pub displacements: &'a [[f64; 2]],
    /// Contact states.
    pub states: &'a [State],
    /// Reactions `μ_e`.
    pub reaction: &'a [f64],
    /// The rigid clusters, when computed.
    pub clusters: Option<&'a RigidClusters>,
}

/// How a contact's line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    /// A solid line.
    Solid,
    /// Dashed (broken contacts).
    Dashed,
    /// Dotted (undecided contacts).
    Dotted,
}

/// One contact's line.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// The two centres.
    pub ends: [[f64; 2]; 2],
    /// The contact's state; `None` when the scene was not solved.
    pub state: Option<State>,
    /// Its colour, `#rrggbb`.
    pub colour: String,
    /// Its line width.
    pub width: f64,
    /// Its dash pattern.
    pub dash: Dash,
    /// For solid contacts, the reaction over the largest one, in `[0, 1]` (the colour map's
    /// argument when not coloured by cluster).
    pub shade: Option<f64>,
    /// For solid contacts in a rigid cluster, the cluster.
    pub cluster: Option<usize>,
}

/// A legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Legend {
    /// The label.
    pub label: String,
    /// Its colour.
    pub colour: String,
    /// What the entry shows.
    pub mark: Mark,
}

/// What a legend entry shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// A disk (a group).
    Disk,
    /// A line with this dash.
    Line(Dash),
    /// A ring (rattlers).
    Ring,
    /// An arrow (displacements).
    Arrow,
}

/// The picture: every primitive both renderers draw, in drawing order.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    /// `[xmin, xmax, ymin, ymax]`: the centres padded by the largest radius.
    pub bounds: [f64; 4],
    /// Disks: centre, radius, fill colour.
    pub disks: Vec<([f64; 2], f64, String)>,
    /// One line per contact, in edge order.
    pub segments: Vec<Segment>,
    /// Particles ringed as rattlers.
    pub rattlers: Vec<usize>,
    /// Arrows from each centre, already scaled, and the scale.
    pub arrows: Option<(Vec<[f64; 2]>, f64)>,
    /// The largest reaction (the colour map's top).
    pub reaction_max: f64,
    /// The legend.
    pub legend: Vec<Legend>,
    /// The title: the scene's name and its status.
    pub title: String,
}

/// The reaction colour map at `t ∈ [0, 1]`: viridis at eight stops, interpolated.
pub fn viridis(t: f64) -> String {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let k = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - k as f64;
    let c: Vec<u8> = (0..3)
        .map(|i| {
            let (a, b) = (f64::from(VIRIDIS[k][i]), f64::from(VIRIDIS[k + 1][i]));
            (a + f * (b - a)).round() as u8
        })
        .collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Decides the picture of `built` with `answer` (none: the network only).
pub fn drawing(
    built: &Built,
    answer: Option<&Answer<'_>>,
    title: &str,
    options: &PlotOptions,
) -> Drawing {
    let p = &built.packing;
    let centres: Vec<[f64; 2]> = p.centres.iter().map(|c| [c.x, c.y]).collect();
    let pad = p.radii.iter().copied().fold(0.0, f64::max);
    let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for c in &centres {
        (xmin, xmax) = (xmin.min(c[0]), xmax.max(c[0]));
        (ymin, ymax) = (ymin.min(c[1]), ymax.max(c[1]));
    }
    let group_colour = |g: usize| GROUP_PALETTE[g % GROUP_PALETTE.len()].to_string();
    let disks = centres
        .iter()
        .zip(&p.radii)
        .zip(&built.boundary.group_of)
        .map(|((&c, &r), g)| {
            let fill = g.map_or_else(|| INTERIOR_COLOUR.to_string(), group_colour);
            (c, r, fill)
        })
        .collect();
    let mut legend: Vec<Legend> = built
        .boundary
        .groups
        .iter()
        .enumerate()
        .map(|(g, group)| Legend {
            label: group.name.clone(),
            colour: group_colour(g),
            mark: Mark::Disk,
        })
        .collect();
    let edges = built.graph.edges();
    let ends = |e: usize| [centres[edges[e][0]], centres[edges[e][1]]];
    let Some(answer) = answer else {
        let segments = (0..edges.len())
            .map(|e| Segment {
                ends: ends(e),
                state: None,
                colour: BROKEN_COLOUR.to_string(),
                width: 0.5,
                dash: Dash::Solid,
                shade: None,
                cluster: None,
            })
            .collect();
        legend.push(Legend {
            label: "contact (not solved)".into(),
            colour: BROKEN_COLOUR.into(),
            mark: Mark::Line(Dash::Solid),
        });
        return Drawing {
            bounds: [xmin - pad, xmax + pad, ymin - pad, ymax + pad],
            disks,
            segments,
            rattlers: Vec::new(),
            arrows: None,
            reaction_max: 0.0,
            legend,
            title: title.to_string(),
        };
    };
    let clusters = answer.clusters.filter(|_| options.clusters);
    let reaction_max = (0..edges.len())
        .filter(|&e| answer.states[e] == State::Solid)
        .map(|e| answer.reaction[e])
        .fold(0.0, f64::max);
    let (thin, thick) = options.linewidths;
    let segments: Vec<Segment> = (0..edges.len())
        .map(|e| {
            let state = answer.states[e];
            let (colour, width, dash, shade, cluster) = match state {
                State::Solid => {
                    let shade = if reaction_max > 0.0 {
                        answer.reaction[e] / reaction_max
                    } else {
                        0.0
                    };
                    let cluster = clusters.and_then(|c| c.contact_cluster[e]);
                    let colour = match (clusters, cluster) {
                        (Some(_), Some(k)) => CLUSTER_PALETTE[k % CLUSTER_PALETTE.len()].into(),
                        (Some(_), None) => "#000000".into(),
                        (None, _) => viridis(shade),
                    };
                    let width = thin + (thick - thin) * shade;
                    (colour, width, Dash::Solid, Some(shade), cluster)
                }
                State::Broken => (BROKEN_COLOUR.into(), 0.6, Dash::Dashed, None, None),
                State::Undecided => (ALERT_COLOUR.into(), 0.8, Dash::Dotted, None, None),
                State::Overlap => (ALERT_COLOUR.into(), 1.6, Dash::Solid, None, None),
                State::InGroup => (BROKEN_COLOUR.into(), 0.4, Dash::Solid, None, None),
            };
            Segment {
                ends: ends(e),
                state: Some(state),
                colour,
                width,
                dash,
                shade,
                cluster,
            }
        })
        .collect();
    legend.push(Legend {
        label: "broken".into(),
        colour: BROKEN_COLOUR.into(),
        mark: Mark::Line(Dash::Dashed),
    });
    if answer.states.contains(&State::Undecided) {
        legend.push(Legend {
            label: "undecided".into(),
            colour: ALERT_COLOUR.into(),
            mark: Mark::Line(Dash::Dotted),
        });
    }
    legend.push(match clusters {
        Some(c) => Legend {
            label: format!("solid, {} rigid clusters", c.clusters.len()),
            colour: CLUSTER_PALETTE[0].into(),
            mark: Mark::Line(Dash::Solid),
        },
        None => Legend {
            label: "solid".into(),
            colour: viridis(0.8),
            mark: Mark::Line(Dash::Solid),
        },
    });
    let rattlers = clusters.map_or_else(Vec::new, |c| c.rattlers.clone());
    if !rattlers.is_empty() {
        legend.push(Legend {
            label: "rattler".into(),
            colour: ALERT_COLOUR.into(),
            mark: Mark::Ring,
        });
    }
    let arrows = options.arrows.then(|| {
        let u = answer.displacements;
        let largest = u.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
        let scale = options.arrow_scale.unwrap_or(if largest > 0.0 {
            2.0 * p.mean_radius() / largest
        } else {
            1.0
        });
        legend.push(Legend {
            label: format!("displacement × {}", three_digits(scale)),
            colour: ALERT_COLOUR.into(),
            mark: Mark::Arrow,
        });
        (
            u.iter().map(|v| [scale * v[0], scale * v[1]]).collect(),
            scale,
        )
    });
    Drawing {
        bounds: [xmin - pad, xmax + pad, ymin - pad, ymax + pad],
        disks,
        segments,
        rattlers,
        arrows,
        reaction_max,
        legend,
        title: title.to_string(),
    }
}

/// `x` to three significant digits, as Python's `{:.3g}`.
fn three_digits(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let exponent = x.abs().log10().floor() as i32;
    if (-4..3).contains(&exponent) {
        let decimals = (2 - exponent).max(0) as usize;
        let text = format!("{x:.decimals$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        }
    } else {
        format!("{x:.2e}")
    }
}

/// Renders `drawing` as SVG text, 800 units wide.
pub fn svg(drawing: &Drawing) -> String {
    let [xmin, xmax, ymin, ymax] = drawing.bounds;
    let width = 800.0;
    let k = width
        / (xmax - xmin)
            .max((ymax - ymin) * 1e-9)
            .max(f64::MIN_POSITIVE);
    let height = (ymax - ymin) * k;
    let map = |v: [f64; 2]| ((v[0] - xmin) * k, (ymax - v[1]) * k);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.1} {height:.1}">"#
    );
    let _ = writeln!(s, "<title>{}</title>", escape(&drawing.title));
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (c, r, fill) in &drawing.disks {
        let (x, y) = map(*c);
        let _ = writeln!(
            s,
            r##"<circle cx="{x:.2}" cy="{y:.2}" r="{:.2}" fill="{fill}" fill-opacity="0.45" stroke="#8c8c8c" stroke-width="0.4"/>"##,
            r * k
        );
    }
    for seg in &drawing.segments {
        let (x1, y1) = map(seg.ends[0]);
        let (x2, y2) = map(seg.ends[1]);
        let dash = match seg.dash {
            Dash::Solid => "",
            Dash::Dashed => r#" stroke-dasharray="3,3""#,
            Dash::Dotted => r#" stroke-dasharray="1,2""#,
        };
        let _ = writeln!(
            s,
            r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" stroke="{}" stroke-width="{:.2}" stroke-linecap="round"{dash}/>"#,
            seg.colour, seg.width
        );
    }
    for &i in &drawing.rattlers {
        let (x, y) = map(drawing.disks[i].0);
        let _ = writeln!(
            s,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="{:.2}" fill="none" stroke="{ALERT_COLOUR}" stroke-width="1.5"/>"#,
            drawing.disks[i].1 * k
        );
    }
    if let Some((arrows, _)) = &drawing.arrows {
        for ((c, _, _), a) in drawing.disks.iter().zip(arrows) {
            let (x1, y1) = map(*c);
            let (x2, y2) = map([c[0] + a[0], c[1] + a[1]]);
            let _ = writeln!(
                s,
                r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" stroke="{ALERT_COLOUR}" stroke-width="1"/>"#
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Writes [`svg`] of `drawing` to `path`.
pub fn write_svg(path: &str, drawing: &Drawing) -> Result<()> {
    std::fs::write(path, svg(drawing)).map_err(|e| Error::Io {
        path: path.to_string(),
        message: e.to_string(),
    })
}
