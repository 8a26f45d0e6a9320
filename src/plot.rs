//! A dependency-free SVG drawing of the network: disks, boundary groups in colour, solid
//! contacts as lines, broken contacts dashed, undecided ones in orange; with rigid clusters,
//! each cluster's contacts in a colour of its own and rattlers ringed in red.

use std::fmt::Write as _;

use nalgebra::Vector2;

use crate::analysis::{ContactState, State};
use crate::build::Built;
use crate::clusters::RigidClusters;
use crate::error::{Error, Result};

const PALETTE: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22",
];

/// The colours of rigid clusters, largest cluster first, cycled.
const CLUSTER_PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// Renders the network as SVG text. Displacements, when given, are drawn as arrows scaled so
/// that the largest is one mean radius long.
pub fn svg(
    built: &Built,
    displacements: Option<&[Vector2<f64>]>,
    states: Option<&[ContactState]>,
    clusters: Option<&RigidClusters>,
) -> String {
    let p = &built.packing;
    let (mut lo, mut hi) = (
        Vector2::repeat(f64::INFINITY),
        Vector2::repeat(f64::NEG_INFINITY),
    );
    for (c, r) in p.centres.iter().zip(&p.radii) {
        lo = lo.inf(&(c.coords - Vector2::repeat(*r)));
        hi = hi.sup(&(c.coords + Vector2::repeat(*r)));
    }
    let size = hi - lo;
    let width = 800.0;
    let k = width / size.x.max(size.y * 1e-9);
    let height = size.y * k;
    let map = |v: Vector2<f64>| ((v.x - lo.x) * k, (hi.y - v.y) * k);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.1} {height:.1}">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (i, (c, r)) in p.centres.iter().zip(&p.radii).enumerate() {
        let (x, y) = map(c.coords);
        let fill = match built.boundary.group_of[i] {
            Some(g) => PALETTE[g % PALETTE.len()],
            None => "#dddddd",
        };
        let _ = writeln!(
            s,
            r##"<circle cx="{x:.2}" cy="{y:.2}" r="{:.2}" fill="{fill}" fill-opacity="0.35" stroke="#999999" stroke-width="0.5"/>"##,
            r * k
        );
    }
    for &i in clusters.map_or(&[][..], |c| &c.rattlers) {
        let (x, y) = map(p.centres[i].coords);
        let _ = writeln!(
            s,
            r##"<circle cx="{x:.2}" cy="{y:.2}" r="{:.2}" fill="none" stroke="#d62728" stroke-width="1.5" stroke-dasharray="2,2"/>"##,
            p.radii[i] * k
        );
    }
    for (e, &[i, j]) in built.graph.edges().iter().enumerate() {
        let (x1, y1) = map(p.centres[i].coords);
        let (x2, y2) = map(p.centres[j].coords);
        let cluster = clusters.and_then(|c| c.contact_cluster[e]);
        let coloured;
        let style = match states.map(|st| st[e].state) {
            Some(State::Solid) if cluster.is_some() => {
                let colour = CLUSTER_PALETTE[cluster.unwrap_or(0) % CLUSTER_PALETTE.len()];
                coloured = format!(r#"stroke="{colour}" stroke-width="2""#);
                coloured.as_str()
            }
            Some(State::Solid) | None => r##"stroke="#000000" stroke-width="1.6""##,
            Some(State::Broken) => {
                r##"stroke="#777777" stroke-width="0.8" stroke-dasharray="3,3""##
            }
            Some(State::Undecided) => r##"stroke="#ff7f0e" stroke-width="1.6""##,
            Some(State::Overlap) => r##"stroke="#d62728" stroke-width="1.6""##,
        };
        let _ = writeln!(
            s,
            r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" {style}/>"#
        );
    }
    if let Some(u) = displacements {
        let umax = u.iter().map(|v| v.norm()).fold(0.0, f64::max);
        if umax > 0.0 {
            let factor = p.mean_radius() / umax;
            for (c, v) in p.centres.iter().zip(u) {
                let (x1, y1) = map(c.coords);
                let (x2, y2) = map(c.coords + v * factor);
                let _ = writeln!(
                    s,
                    r##"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" stroke="#d62728" stroke-width="1"/>"##
                );
            }
        }
    }
    s.push_str("</svg>\n");
    s
}

/// Writes [`svg`] to `path`.
pub fn write_svg(
    path: &str,
    built: &Built,
    displacements: Option<&[Vector2<f64>]>,
    states: Option<&[ContactState]>,
    clusters: Option<&RigidClusters>,
) -> Result<()> {
    std::fs::write(path, svg(built, displacements, states, clusters)).map_err(|e| Error::Io {
        path: path.to_string(),
        message: e.to_string(),
    })
}
