//! The picture of a network, defined once: [`drawing`] decides what is drawn and how (disks in
//! their group's colour, solid contacts as lines whose width and colour follow the reaction,
//! on a linear or logarithmic scale, or the rigid cluster, broken contacts dashed, undecided
//! dotted, contacts inside one wall plain grey, rattlers ringed, displacement arrows when
//! asked, a legend, a colour bar and a title with the counts), and two renderers draw it:
//! [`svg`] here, and matplotlib in Python's `granet.plot`.

use std::fmt::Write as _;

use crate::analysis::clusters::RigidClusters;
use crate::analysis::State;
use crate::error::{Error, Result};
use crate::model::build::Built;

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
/// Contacts whose two ends are in the same boundary group (they move rigidly together).
pub const WALL_COLOUR: &str = "#a6a6a6";

/// How many decades below the largest reaction a logarithmic colour scale reaches at most, so
/// that one tiny reaction cannot stretch it.
pub const LOG_DECADES: f64 = 4.0;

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
    /// Colour and widen solid contacts by the logarithm of the reaction (down to
    /// [`LOG_DECADES`] below the largest) instead of the reaction itself.
    pub log_force: bool,
}

impl Default for PlotOptions {
    fn default() -> Self {
        PlotOptions {
            clusters: true,
            arrows: false,
            arrow_scale: None,
            linewidths: (0.6, 5.0),
            log_force: false,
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
    /// For solid contacts, the reaction's place on the colour scale, in `[0, 1]` (the colour
    /// map's argument when not coloured by cluster); `None` for the others and wall contacts.
    pub shade: Option<f64>,
    /// Whether both ends are in the same boundary group.
    pub wall: bool,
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

/// The colour bar of the reaction scale.
#[derive(Debug, Clone, PartialEq)]
pub struct ColourBar {
    /// The reaction at the bottom (shade 0).
    pub low: f64,
    /// The reaction at the top (shade 1): the largest solid one.
    pub high: f64,
    /// Whether the scale is logarithmic.
    pub log: bool,
    /// Ticks: the shade where each sits and its label.
    pub ticks: Vec<(f64, String)>,
    /// The bar's label.
    pub label: String,
}

impl ColourBar {
    /// The place of reaction `r` on the scale, in `[0, 1]`.
    pub fn shade(&self, r: f64) -> f64 {
        let t = if self.log {
            if self.high <= self.low {
                f64::from(u8::from(r >= self.high))
            } else if r <= self.low {
                0.0
            } else {
                (r / self.low).ln() / (self.high / self.low).ln()
            }
        } else if self.high > self.low {
            (r - self.low) / (self.high - self.low)
        } else {
            0.0
        };
        if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// The scale of `reactions` (positive, finite), linear from 0 or logarithmic.
    fn of(reactions: &[f64], log: bool) -> ColourBar {
        let high = reactions.iter().copied().fold(0.0, f64::max);
        if log && high > 0.0 {
            let smallest = reactions
                .iter()
                .copied()
                .filter(|&r| r > 0.0)
                .fold(high, f64::min);
            let low = smallest.max(high * 10f64.powf(-LOG_DECADES));
            let mut ticks: Vec<(f64, String)> = Vec::new();
            let (a, b) = (low.log10().ceil() as i32, high.log10().floor() as i32);
            let bar = ColourBar {
                low,
                high,
                log: true,
                ticks: Vec::new(),
                label: "reaction μ (log)".into(),
            };
            for k in a..=b {
                ticks.push((bar.shade(10f64.powi(k)), format!("1e{k}")));
            }
            if ticks.len() < 2 {
                ticks = vec![(0.0, three_digits(low)), (1.0, three_digits(high))];
            }
            return ColourBar { ticks, ..bar };
        }
        let ticks = (0..=4)
            .map(|k| {
                let t = f64::from(k) / 4.0;
                (t, three_digits(t * high))
            })
            .collect();
        ColourBar {
            low: 0.0,
            high,
            log: false,
            ticks,
            label: "reaction μ".into(),
        }
    }
}

/// The picture: every primitive both renderers draw, in drawing order.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    /// `[xmin, xmax, ymin, ymax]`: the centres padded by the largest radius, and the arrows'
    /// tips.
    pub bounds: [f64; 4],
    /// Disks: centre, radius, fill colour.
    pub disks: Vec<([f64; 2], f64, String)>,
    /// One line per contact, in edge order.
    pub segments: Vec<Segment>,
    /// Particles ringed as rattlers.
    pub rattlers: Vec<usize>,
    /// Arrows from each centre, already scaled, and the scale.
    pub arrows: Option<(Vec<[f64; 2]>, f64)>,
    /// The largest reaction of a solid contact outside the walls (the colour map's top).
    pub reaction_max: f64,
    /// The colour bar, when solid contacts are coloured by reaction.
    pub colour_bar: Option<ColourBar>,
    /// The legend.
    pub legend: Vec<Legend>,
    /// The title: the scene's name, its status and the counts.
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

/// Decides the picture of `built` with `answer` (none: the network only). `title` opens the
/// title (the report's [`Report::title`](crate::Report::title)); the counts follow it.
pub fn drawing(
    built: &Built,
    answer: Option<&Answer<'_>>,
    title: &str,
    options: &PlotOptions,
) -> Drawing {
    let network = Network::of(built);
    let disks = network.disks(built);
    let mut legend = group_legend(built);
    let counts = format!(
        "{} particles, {} contacts",
        built.packing.len(),
        network.edges.len()
    );
    let Some(answer) = answer else {
        return unsolved_drawing(&network, disks, legend, &format!("{title} · {counts}"));
    };
    let clusters = answer.clusters.filter(|_| options.clusters);
    let bar = reaction_scale(&network, answer, options.log_force);
    let segments = solved_segments(&network, answer, &bar, clusters, options.linewidths);
    legend.extend(state_legend(&network, answer.states, clusters));
    let rattlers = clusters.map_or_else(Vec::new, |c| c.rattlers.clone());
    if !rattlers.is_empty() {
        legend.push(Legend {
            label: "rattler".into(),
            colour: ALERT_COLOUR.into(),
            mark: Mark::Ring,
        });
    }
    let arrows = options.arrows.then(|| {
        let arrows = displacement_arrows(
            answer.displacements,
            options.arrow_scale,
            built.packing.mean_radius(),
        );
        legend.push(Legend {
            label: format!("displacement × {}", three_digits(arrows.1)),
            colour: ALERT_COLOUR.into(),
            mark: Mark::Arrow,
        });
        arrows
    });
    let reaction_max = bar.high;
    Drawing {
        bounds: bounds(&disks, arrows.as_ref().map(|(a, _)| a.as_slice())),
        disks,
        segments,
        rattlers,
        arrows,
        reaction_max,
        colour_bar: (clusters.is_none() && reaction_max > 0.0).then_some(bar),
        legend,
        title: format!("{title} · {counts}: {}", state_counts(answer.states)),
    }
}

/// What every step of a drawing reads of the network: the centres, the contacts, and which
/// contacts join two particles of one wall (those move rigidly and are drawn plain grey).
struct Network<'a> {
    /// Each particle's centre.
    centres: Vec<[f64; 2]>,
    /// The contacts, in edge order.
    edges: &'a [[usize; 2]],
    /// Per contact, whether both ends are in the same boundary group.
    wall: Vec<bool>,
}

impl<'a> Network<'a> {
    /// The centres, contacts and wall contacts of `built`.
    fn of(built: &'a Built) -> Self {
        let group_of = &built.boundary.group_of;
        let edges = built.graph.edges();
        let wall = edges
            .iter()
            .map(|&[i, j]| group_of[i].is_some() && group_of[i] == group_of[j])
            .collect();
        Network {
            centres: built.packing.centres.iter().map(|c| [c.x, c.y]).collect(),
            edges,
            wall,
        }
    }

    /// The two centres contact `e` joins.
    fn ends(&self, e: usize) -> [[f64; 2]; 2] {
        let [i, j] = self.edges[e];
        [self.centres[i], self.centres[j]]
    }

    /// The disks: each particle filled in its group's colour, or the interior's.
    fn disks(&self, built: &Built) -> Vec<([f64; 2], f64, String)> {
        self.centres
            .iter()
            .zip(&built.packing.radii)
            .zip(&built.boundary.group_of)
            .map(|((&c, &r), g)| {
                let fill = g.map_or_else(|| INTERIOR_COLOUR.to_string(), group_colour);
                (c, r, fill)
            })
            .collect()
    }
}

/// Group `g`'s colour, cycling through [`GROUP_PALETTE`].
fn group_colour(g: usize) -> String {
    GROUP_PALETTE[g % GROUP_PALETTE.len()].to_string()
}

/// The legend's first entries: one disk per boundary group, in scene order.
fn group_legend(built: &Built) -> Vec<Legend> {
    built
        .boundary
        .groups
        .iter()
        .enumerate()
        .map(|(g, group)| Legend {
            label: group.name.clone(),
            colour: group_colour(g),
            mark: Mark::Disk,
        })
        .collect()
}

/// The picture of a scene without an answer: every contact a thin grey line, titled `title`.
fn unsolved_drawing(
    network: &Network<'_>,
    disks: Vec<([f64; 2], f64, String)>,
    mut legend: Vec<Legend>,
    title: &str,
) -> Drawing {
    let segments = (0..network.edges.len())
        .map(|e| Segment {
            ends: network.ends(e),
            state: None,
            colour: BROKEN_COLOUR.to_string(),
            width: 0.5,
            dash: Dash::Solid,
            shade: None,
            wall: network.wall[e],
            cluster: None,
        })
        .collect();
    legend.push(Legend {
        label: "contact (not solved)".into(),
        colour: BROKEN_COLOUR.into(),
        mark: Mark::Line(Dash::Solid),
    });
    Drawing {
        bounds: bounds(&disks, None),
        disks,
        segments,
        rattlers: Vec::new(),
        arrows: None,
        reaction_max: 0.0,
        colour_bar: None,
        legend,
        title: title.to_string(),
    }
}

/// The reaction scale: over the finite, non-negative reactions of the solid contacts outside
/// the walls, linear or logarithmic.
fn reaction_scale(network: &Network<'_>, answer: &Answer<'_>, log: bool) -> ColourBar {
    let scaled: Vec<f64> = (0..network.edges.len())
        .filter(|&e| answer.states[e] == State::Solid && !network.wall[e])
        .map(|e| answer.reaction[e])
        .filter(|r| r.is_finite() && *r >= 0.0)
        .collect();
    ColourBar::of(&scaled, log)
}

/// One line per contact, drawn by its state: wall contacts grey, solid ones coloured by
/// cluster or reaction and widened by reaction between `linewidths`, broken ones dashed,
/// undecided ones dotted, overlaps thick.
fn solved_segments(
    network: &Network<'_>,
    answer: &Answer<'_>,
    bar: &ColourBar,
    clusters: Option<&RigidClusters>,
    linewidths: (f64, f64),
) -> Vec<Segment> {
    let (thin, thick) = linewidths;
    (0..network.edges.len())
        .map(|e| {
            let state = answer.states[e];
            let wall = network.wall[e];
            let (colour, width, dash, shade, cluster) = match state {
                _ if wall => (WALL_COLOUR.into(), 1.0, Dash::Solid, None, None),
                State::Solid => {
                    let shade = bar.shade(answer.reaction[e]);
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
                State::InGroup => (WALL_COLOUR.into(), 1.0, Dash::Solid, None, None),
            };
            Segment {
                ends: network.ends(e),
                state: Some(state),
                colour,
                width,
                dash,
                shade,
                wall,
                cluster,
            }
        })
        .collect()
}

/// How many of `states` are `state`.
fn count(states: &[State], state: State) -> usize {
    states.iter().filter(|&&t| t == state).count()
}

/// The legend's contact entries: solid (by cluster or reaction) and broken always, undecided,
/// overlap and wall contacts when there are any.
fn state_legend(
    network: &Network<'_>,
    states: &[State],
    clusters: Option<&RigidClusters>,
) -> Vec<Legend> {
    let mut legend = vec![match clusters {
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
    }];
    legend.push(Legend {
        label: "broken".into(),
        colour: BROKEN_COLOUR.into(),
        mark: Mark::Line(Dash::Dashed),
    });
    if count(states, State::Undecided) > 0 {
        legend.push(Legend {
            label: "undecided".into(),
            colour: ALERT_COLOUR.into(),
            mark: Mark::Line(Dash::Dotted),
        });
    }
    if count(states, State::Overlap) > 0 {
        legend.push(Legend {
            label: "overlap".into(),
            colour: ALERT_COLOUR.into(),
            mark: Mark::Line(Dash::Solid),
        });
    }
    if network.wall.iter().any(|&w| w) {
        legend.push(Legend {
            label: "wall contact".into(),
            colour: WALL_COLOUR.into(),
            mark: Mark::Line(Dash::Solid),
        });
    }
    legend
}

/// The displacement arrows, scaled by `scale` or else so that the largest is two mean radii
/// long (non-finite components drawn as 0), and the scale used.
fn displacement_arrows(
    u: &[[f64; 2]],
    scale: Option<f64>,
    mean_radius: f64,
) -> (Vec<[f64; 2]>, f64) {
    let largest = u
        .iter()
        .map(|v| v[0].hypot(v[1]))
        .filter(|l| l.is_finite())
        .fold(0.0, f64::max);
    let scale = scale.filter(|s| s.is_finite()).unwrap_or(if largest > 0.0 {
        2.0 * mean_radius / largest
    } else {
        1.0
    });
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    (
        u.iter()
            .map(|v| [finite(scale * v[0]), finite(scale * v[1])])
            .collect(),
        scale,
    )
}

/// The title's counts of states: solid and broken always, the others when there are any.
fn state_counts(states: &[State]) -> String {
    let mut text = format!(
        "{} solid, {} broken",
        count(states, State::Solid),
        count(states, State::Broken)
    );
    for (n, word) in [
        (count(states, State::Undecided), "undecided"),
        (count(states, State::Overlap), "overlapping"),
        (count(states, State::InGroup), "within a wall"),
    ] {
        if n > 0 {
            text += &format!(", {n} {word}");
        }
    }
    text
}

/// `[xmin, xmax, ymin, ymax]` of the disks and the arrows' tips.
fn bounds(disks: &[([f64; 2], f64, String)], arrows: Option<&[[f64; 2]]>) -> [f64; 4] {
    let mut b = [f64::MAX, f64::MIN, f64::MAX, f64::MIN];
    let mut take = |x: f64, y: f64| {
        b = [b[0].min(x), b[1].max(x), b[2].min(y), b[3].max(y)];
    };
    for (k, (c, r, _)) in disks.iter().enumerate() {
        take(c[0] - r, c[1] - r);
        take(c[0] + r, c[1] + r);
        if let Some(a) = arrows.and_then(|a| a.get(k)) {
            take(c[0] + a[0], c[1] + a[1]);
        }
    }
    if disks.is_empty() {
        return [0.0, 1.0, 0.0, 1.0];
    }
    // A margin of 1% of the larger side, so that no line cap or arrow head touches the edge.
    let margin = 0.01 * (b[1] - b[0]).max(b[3] - b[2]);
    [b[0] - margin, b[1] + margin, b[2] - margin, b[3] + margin]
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

/// The SVG canvas: margins around the network, the title's band above, the legend's below,
/// the colour bar's on the right.
mod layout {
    /// The network's width on the canvas.
    pub const PLOT_WIDTH: f64 = 800.0;
    /// The margin around everything.
    pub const MARGIN: f64 = 10.0;
    /// The title's band.
    pub const TITLE_BAND: f64 = 30.0;
    /// The colour bar's band.
    pub const BAR_BAND: f64 = 100.0;
    /// One legend entry's cell.
    pub const LEGEND_CELL: (f64, f64) = (200.0, 20.0);
    /// A character's width over the font size (an upper bound for sans-serif text).
    pub const CHAR_WIDTH: f64 = 0.62;
}

/// `text` cut to at most `width` units at `size` (ending in "…" when cut).
fn fit(text: &str, width: f64, size: f64) -> String {
    let most = (width / (layout::CHAR_WIDTH * size)).floor().max(1.0) as usize;
    if text.chars().count() <= most {
        return text.to_string();
    }
    let mut cut: String = text.chars().take(most.saturating_sub(1)).collect();
    cut.push('…');
    cut
}

/// Renders `drawing` as SVG text: the network 800 units wide, the title above, the legend
/// below and the colour bar on the right, every primitive inside the canvas.
pub fn svg(drawing: &Drawing) -> String {
    let canvas = Canvas::of(drawing);
    let mut s = String::new();
    write_frame(&mut s, &canvas, &drawing.title);
    write_disks(&mut s, &canvas, &drawing.disks);
    write_segments(&mut s, &canvas, &drawing.segments);
    write_rattlers(&mut s, &canvas, drawing);
    if let Some((arrows, _)) = &drawing.arrows {
        write_arrows(&mut s, &canvas, &drawing.disks, arrows);
    }
    if let Some(bar) = &drawing.colour_bar {
        write_colour_bar(&mut s, &canvas, bar);
    }
    write_legend(&mut s, &canvas, &drawing.legend);
    s.push_str("</svg>\n");
    s
}

/// Where everything sits on the SVG canvas: the network's scale and origin, the canvas's size
/// and the bands of the title, the colour bar and the legend.
struct Canvas {
    /// The network's left and top edges, `xmin` and `ymax`.
    origin: [f64; 2],
    /// Canvas units per network unit.
    k: f64,
    /// The canvas's width.
    width: f64,
    /// The canvas's height.
    height: f64,
    /// The top of the network (below the title's band).
    top: f64,
    /// The colour bar's height.
    bar_height: f64,
    /// The top of the legend's band.
    legend_top: f64,
    /// Legend entries per row.
    per_row: usize,
}

impl Canvas {
    /// The canvas of `drawing`: 800 units for the network's width, the height to scale.
    fn of(drawing: &Drawing) -> Self {
        use layout::*;
        let [xmin, xmax, ymin, ymax] = drawing.bounds;
        let k = PLOT_WIDTH
            / (xmax - xmin)
                .max((ymax - ymin) * 1e-9)
                .max(f64::MIN_POSITIVE);
        let plot_height = ((ymax - ymin) * k).max(1.0);
        let bar_width = if drawing.colour_bar.is_some() {
            BAR_BAND
        } else {
            0.0
        };
        let width = 2.0 * MARGIN + PLOT_WIDTH + bar_width;
        let per_row = ((width - 2.0 * MARGIN) / LEGEND_CELL.0).floor().max(1.0) as usize;
        let rows = drawing.legend.len().div_ceil(per_row);
        let bar_height = plot_height.clamp(120.0, 320.0);
        let body = plot_height.max(if drawing.colour_bar.is_some() {
            bar_height + 36.0
        } else {
            0.0
        });
        let top = MARGIN + TITLE_BAND;
        let legend_top = top + body + MARGIN;
        let height = legend_top + rows as f64 * LEGEND_CELL.1 + MARGIN;
        Canvas {
            origin: [xmin, ymax],
            k,
            width,
            height,
            top,
            bar_height,
            legend_top,
            per_row,
        }
    }

    /// The canvas point of network point `v` (the canvas's `y` grows downwards).
    fn map(&self, v: [f64; 2]) -> (f64, f64) {
        (
            layout::MARGIN + (v[0] - self.origin[0]) * self.k,
            self.top + (self.origin[1] - v[1]) * self.k,
        )
    }
}

/// The `<svg>` element's opening, the `<title>`, the white background and the title's text,
/// its size fitted to the canvas's width.
fn write_frame(s: &mut String, canvas: &Canvas, title: &str) {
    use layout::*;
    let Canvas { width, height, .. } = *canvas;
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.1} {height:.1}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, "<title>{}</title>", escape(title));
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let title_chars = title.chars().count().max(1) as f64;
    let title_size = ((width - 2.0 * MARGIN) / (CHAR_WIDTH * title_chars)).clamp(9.0, 15.0);
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" font-size="{title_size:.1}" text-anchor="middle">{}</text>"#,
        width / 2.0,
        MARGIN + 0.7 * TITLE_BAND,
        escape(&fit(title, width - 2.0 * MARGIN, title_size))
    );
}

/// The disks, translucent in their fill colour with a grey outline.
fn write_disks(s: &mut String, canvas: &Canvas, disks: &[([f64; 2], f64, String)]) {
    for (c, r, fill) in disks {
        let (x, y) = canvas.map(*c);
        let _ = writeln!(
            s,
            r##"<circle cx="{x:.2}" cy="{y:.2}" r="{:.2}" fill="{fill}" fill-opacity="0.45" stroke="#8c8c8c" stroke-width="0.4"/>"##,
            r * canvas.k
        );
    }
}

/// The contacts, one line each in its colour, width and dash.
fn write_segments(s: &mut String, canvas: &Canvas, segments: &[Segment]) {
    for seg in segments {
        let (x1, y1) = canvas.map(seg.ends[0]);
        let (x2, y2) = canvas.map(seg.ends[1]);
        let _ = writeln!(
            s,
            r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" stroke="{}" stroke-width="{:.2}" stroke-linecap="round"{}/>"#,
            seg.colour,
            seg.width,
            dash_attribute(seg.dash)
        );
    }
}

/// A ring around each rattler's disk.
fn write_rattlers(s: &mut String, canvas: &Canvas, drawing: &Drawing) {
    for &i in &drawing.rattlers {
        let (x, y) = canvas.map(drawing.disks[i].0);
        let _ = writeln!(
            s,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="{:.2}" fill="none" stroke="{ALERT_COLOUR}" stroke-width="1.5"/>"#,
            drawing.disks[i].1 * canvas.k
        );
    }
}

/// The displacement arrows from each disk's centre, with a head when longer than 3 units.
fn write_arrows(
    s: &mut String,
    canvas: &Canvas,
    disks: &[([f64; 2], f64, String)],
    arrows: &[[f64; 2]],
) {
    for ((c, _, _), a) in disks.iter().zip(arrows) {
        let (x1, y1) = canvas.map(*c);
        let (x2, y2) = canvas.map([c[0] + a[0], c[1] + a[1]]);
        let _ = writeln!(
            s,
            r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" stroke="{ALERT_COLOUR}" stroke-width="1"/>"#
        );
        let (dx, dy) = (x2 - x1, y2 - y1);
        let length = dx.hypot(dy);
        if length > 3.0 {
            // A head of 3 units, its back corners inside the arrow's own span.
            let (ux, uy) = (dx / length, dy / length);
            let (bx, by) = (x2 - 3.0 * ux, y2 - 3.0 * uy);
            let _ = writeln!(
                s,
                r#"<path d="M {x2:.2} {y2:.2} L {:.2} {:.2} L {:.2} {:.2} Z" fill="{ALERT_COLOUR}"/>"#,
                bx - 1.5 * uy,
                by + 1.5 * ux,
                bx + 1.5 * uy,
                by - 1.5 * ux
            );
        }
    }
}

/// The colour bar right of the network: the viridis gradient, its ticks and labels, and the
/// bar's label underneath.
fn write_colour_bar(s: &mut String, canvas: &Canvas, bar: &ColourBar) {
    use layout::*;
    let x0 = MARGIN + PLOT_WIDTH + 20.0;
    let (y0, w, bar_height) = (canvas.top, 14.0, canvas.bar_height);
    let _ = writeln!(
        s,
        r#"<defs><linearGradient id="reaction" x1="0" y1="1" x2="0" y2="0">"#
    );
    for stop in 0..=16 {
        let t = f64::from(stop) / 16.0;
        let _ = writeln!(s, r#"<stop offset="{t:.4}" stop-color="{}"/>"#, viridis(t));
    }
    let _ = writeln!(s, "</linearGradient></defs>");
    let _ = writeln!(
        s,
        r##"<rect x="{x0:.1}" y="{y0:.1}" width="{w:.1}" height="{bar_height:.1}" fill="url(#reaction)" stroke="#595959" stroke-width="0.5"/>"##
    );
    for (t, label) in &bar.ticks {
        let y = y0 + (1.0 - t) * bar_height;
        let _ = writeln!(
            s,
            r##"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#595959" stroke-width="0.8"/>"##,
            x0 + w,
            x0 + w + 4.0
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="10">{}</text>"#,
            x0 + w + 6.0,
            y + 3.5,
            escape(&fit(label, BAR_BAND - w - 30.0, 10.0))
        );
    }
    // The label under the bar, its parenthesis on a second line.
    let (name, note) = match bar.label.split_once(" (") {
        Some((name, note)) => (name.to_string(), format!("({note}")),
        None => (bar.label.clone(), String::new()),
    };
    for (line, text) in [name, note].iter().enumerate() {
        if text.is_empty() {
            continue;
        }
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="10">{}</text>"#,
            x0 - 10.0,
            y0 + bar_height + 16.0 + 12.0 * line as f64,
            escape(&fit(text, BAR_BAND - 10.0, 10.0))
        );
    }
}

/// The legend below the network, entries in rows of cells: each its mark and its label.
fn write_legend(s: &mut String, canvas: &Canvas, legend: &[Legend]) {
    use layout::*;
    for (n, entry) in legend.iter().enumerate() {
        let x = MARGIN + (n % canvas.per_row) as f64 * LEGEND_CELL.0;
        let y =
            canvas.legend_top + (n / canvas.per_row) as f64 * LEGEND_CELL.1 + LEGEND_CELL.1 / 2.0;
        write_mark(s, entry.mark, &entry.colour, x, y);
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="12">{}</text>"#,
            x + 28.0,
            y + 4.0,
            escape(&fit(&entry.label, LEGEND_CELL.0 - 34.0, 12.0))
        );
    }
}

/// A legend entry's mark in `colour`, in the cell whose left edge is `x` and middle `y`.
fn write_mark(s: &mut String, mark: Mark, colour: &str, x: f64, y: f64) {
    let _ = match mark {
        Mark::Disk => writeln!(
            s,
            r#"<circle cx="{:.1}" cy="{y:.1}" r="5" fill="{colour}" fill-opacity="0.7"/>"#,
            x + 12.0
        ),
        Mark::Ring => writeln!(
            s,
            r#"<circle cx="{:.1}" cy="{y:.1}" r="5" fill="none" stroke="{colour}" stroke-width="1.5"/>"#,
            x + 12.0
        ),
        Mark::Arrow => writeln!(
            s,
            r#"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{colour}" stroke-width="1"/><path d="M {:.1} {y:.1} L {:.1} {:.1} L {:.1} {:.1} Z" fill="{colour}"/>"#,
            x + 2.0,
            x + 22.0,
            x + 22.0,
            x + 18.0,
            y - 2.5,
            x + 18.0,
            y + 2.5
        ),
        Mark::Line(dash) => writeln!(
            s,
            r#"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{colour}" stroke-width="2.5"{}/>"#,
            x + 2.0,
            x + 22.0,
            dash_attribute(dash)
        ),
    };
}

fn dash_attribute(dash: Dash) -> &'static str {
    match dash {
        Dash::Solid => "",
        Dash::Dashed => r#" stroke-dasharray="3,3""#,
        Dash::Dotted => r#" stroke-dasharray="1,2""#,
    }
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

/// The picture of a run's answer as its report has it (contact rows, displacements, rigid
/// clusters), titled by the report; the network alone when the run has no solution.
pub fn drawing_of(outcome: &crate::Outcome, options: &PlotOptions) -> Drawing {
    let report = &outcome.report;
    let (states, reaction): (Vec<State>, Vec<f64>) = report
        .contacts
        .iter()
        .flatten()
        .map(|c| (c.state, c.reaction))
        .unzip();
    let answer = report
        .displacements
        .as_ref()
        .filter(|_| report.contacts.is_some())
        .map(|u| Answer {
            displacements: u,
            states: &states,
            reaction: &reaction,
            clusters: report.rigid_clusters.as_ref(),
        });
    drawing(&outcome.built, answer.as_ref(), &report.title(), options)
}
