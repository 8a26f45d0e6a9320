//! Boundary groups and their prescribed rigid motions `u = c + alpha K (x - x*)`.

use nalgebra::{Point2, Vector2};
use serde::Serialize;

use crate::error::{Error, Result};
use crate::model::graph::ContactGraph;
use crate::model::packing::Packing;
use crate::model::scene::GroupSpec;

/// `K v` with `K = [[0, 1], [-1, 0]]`: a clockwise quarter turn.
pub fn quarter_turn(v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(v.y, -v.x)
}

/// Relative boundary-feasibility tolerance: the walls may shorten an edge between two boundary
/// particles by at most this times the wall-motion scale (and the size of the motion's terms),
/// times `1 + |x| / L_e` for the rounding of the direction `q_e`, before the input is rejected as
/// interpenetrating; see [`Boundary::feasibility_tolerance`]. About 4500 ulps: a shortening this
/// small is rounding of a rigid motion (`a_e = 0` in exact arithmetic), not a wall motion.
pub const FEASIBILITY_TOLERANCE: f64 = 1e-12;

/// A boundary edge that the walls shorten by no more than the feasibility tolerance: accepted,
/// taken as zero, and reported.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RoundedShortening {
    /// The edge id.
    pub edge: usize,
    /// Smaller end.
    pub i: usize,
    /// Larger end.
    pub j: usize,
    /// `a_e < 0`, physical length.
    pub elongation: f64,
    /// The edge's tolerance ([`Boundary::feasibility_tolerance`]).
    pub tolerance: f64,
}

/// One boundary group with its rigid motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The name used in messages and reports.
    pub name: String,
    /// Member ids, ascending.
    pub members: Vec<usize>,
    /// The translation `c`.
    pub translate: Vector2<f64>,
    /// The infinitesimal rotation `alpha` (clockwise positive).
    pub rotate: f64,
    /// The centre of rotation `x*`.
    pub about: Point2<f64>,
}

impl Group {
    /// The displacement the group prescribes at `x`.
    pub fn displacement(&self, x: &Point2<f64>) -> Vector2<f64> {
        self.translate + self.rotate * quarter_turn(x - self.about)
    }
}

/// Which particles are boundary, their prescribed displacements, and the interior numbering.
#[derive(Debug, Clone, PartialEq)]
pub struct Boundary {
    /// The groups, in scene order.
    pub groups: Vec<Group>,
    /// The group of each particle (`None`: interior).
    pub group_of: Vec<Option<usize>>,
    /// Prescribed displacement of each particle (zero for interior ones).
    pub prescribed: Vec<Vector2<f64>>,
    /// Interior particle ids, ascending; interior particle `interior[k]` owns unknowns `2k, 2k+1`.
    pub interior: Vec<usize>,
    /// The interior index of each particle.
    pub column: Vec<Option<usize>>,
}

impl Boundary {
    /// Resolves the scene's groups against the packing.
    pub fn from_spec(packing: &Packing, specs: &[GroupSpec]) -> Result<Self> {
        let n = packing.len();
        let mut group_of: Vec<Option<usize>> = vec![None; n];
        let mut groups = Vec::with_capacity(specs.len());
        for (k, spec) in specs.iter().enumerate() {
            let name = spec.label(k);
            if let Some(first) = groups.iter().position(|g: &Group| g.name == name) {
                return Err(Error::field(
                    format!("groups[{k}].name"),
                    format!("{name:?} is already the name of groups[{first}]"),
                ));
            }
            let mut members = match (&spec.particles, spec.side) {
                (Some(ids), _) => ids.clone(),
                (None, Some(side)) => match &packing.lattice {
                    Some(lattice) => lattice.side(side),
                    None => {
                        return Err(Error::field(
                            format!("groups[{k}].side ({name})"),
                            "`side` selects particles of a generated packing",
                        ))
                    }
                },
                (None, None) => {
                    return Err(Error::field(
                        format!("groups[{k}] ({name})"),
                        "give `particles` or `side`",
                    ))
                }
            };
            if members.is_empty() {
                return Err(Error::field(
                    format!("groups[{k}].particles ({name})"),
                    "the group has no particles",
                ));
            }
            members.sort_unstable();
            for w in members.windows(2) {
                if w[0] == w[1] {
                    return Err(Error::field(
                        format!("groups[{k}].particles ({name})"),
                        format!("particle {} is listed twice", w[0]),
                    ));
                }
            }
            for &id in &members {
                if id >= n {
                    return Err(Error::ParticleOutOfRange {
                        field: format!("groups[{k}].particles ({name})"),
                        id,
                        count: n,
                    });
                }
                if let Some(other) = group_of[id] {
                    return Err(Error::ParticleInTwoGroups {
                        particle: id,
                        first: groups_label(&groups, other),
                        second: name,
                    });
                }
                group_of[id] = Some(k);
            }
            let about = match spec.about {
                Some([x, y]) => Point2::new(x, y),
                None => centroid(members.iter().map(|&i| packing.centres[i])),
            };
            groups.push(Group {
                name,
                members,
                translate: Vector2::new(spec.translate[0], spec.translate[1]),
                rotate: spec.rotate,
                about,
            });
        }
        let prescribed = (0..n)
            .map(|i| match group_of[i] {
                Some(g) => groups[g].displacement(&packing.centres[i]),
                None => Vector2::zeros(),
            })
            .collect();
        let interior: Vec<usize> = (0..n).filter(|&i| group_of[i].is_none()).collect();
        let mut column = vec![None; n];
        for (k, &i) in interior.iter().enumerate() {
            column[i] = Some(k);
        }
        Ok(Boundary {
            groups,
            group_of,
            prescribed,
            interior,
            column,
        })
    }

    /// Whether particle `i` is in a group.
    pub fn is_boundary(&self, i: usize) -> bool {
        self.group_of[i].is_some()
    }

    /// The length scale of the wall motion: the largest prescribed displacement, or, when every
    /// wall is at rest, `fallback` (so that relative tolerances stay meaningful for `u = 0`).
    pub fn motion_scale(&self, fallback: f64) -> f64 {
        let w = self.prescribed.iter().map(|u| u.norm()).fold(0.0, f64::max);
        if w > 0.0 {
            w
        } else {
            fallback
        }
    }

    /// The elongations `a_e = (g_j - g_i) . q_e` that the walls alone impose on the edges whose
    /// two ends are boundary particles, as `(edge id, a_e)`.
    pub fn boundary_elongations(
        &self,
        graph: &ContactGraph,
        directions: &[Vector2<f64>],
    ) -> Vec<(usize, f64)> {
        graph
            .edges()
            .iter()
            .enumerate()
            .filter(|(_, &[i, j])| self.is_boundary(i) && self.is_boundary(j))
            .map(|(e, &[i, j])| (e, self.imposed_elongation(i, j, &directions[e])))
            .collect()
    }

    /// `a_e = (g_j - g_i) · q_e` for an edge `(i, j)` with direction `q`. Exactly zero when both
    /// ends are in one group: a rigid motion keeps every distance to first order (`K` is
    /// antisymmetric), and computing it would only give rounding (seen: -1e-19 on every edge
    /// of a rotating wall).
    pub fn imposed_elongation(&self, i: usize, j: usize, q: &Vector2<f64>) -> f64 {
        match (self.group_of[i], self.group_of[j]) {
            (Some(a), Some(b)) if a == b => 0.0,
            _ => (self.prescribed[j] - self.prescribed[i]).dot(q),
        }
    }

    /// The size of the terms that make up the prescribed displacement of boundary particle `i`:
    /// `|c| + |α| (|x_i| + |x*|)`. Rounding in `c + α K (x_i - x*)` is a few ulps of this.
    pub fn motion_terms(&self, i: usize, x: &Point2<f64>) -> f64 {
        match self.group_of[i] {
            Some(g) => {
                let group = &self.groups[g];
                group.translate.norm()
                    + group.rotate.abs() * (x.coords.norm() + group.about.coords.norm())
            }
            None => 0.0,
        }
    }

    /// The boundary-feasibility tolerance of edge `e = (i, j)` joining two boundary particles:
    /// a wall-imposed elongation `a_e` with `|a_e|` at most this is zero (see
    /// [`FEASIBILITY_TOLERANCE`]):
    ///
    /// ```text
    /// tol_e = FEASIBILITY_TOLERANCE · max(s, m_i, m_j) · (1 + max(|x_i|, |x_j|) / L_e)
    /// ```
    ///
    /// `s = scale` the wall-motion scale ([`Boundary::motion_scale`]), `m_i` the size of the terms of
    /// the rigid motion ([`Boundary::motion_terms`]), `L_e = |x_j - x_i|` the edge length: the
    /// first factor bounds the rounding of `g_j - g_i`, the second that of `q_e`, whose
    /// components carry an error of a few ulps of `max |x| / L_e`.
    pub fn feasibility_tolerance(
        &self,
        centres: &[Point2<f64>],
        i: usize,
        j: usize,
        scale: f64,
    ) -> f64 {
        let scale = scale
            .max(self.motion_terms(i, &centres[i]))
            .max(self.motion_terms(j, &centres[j]));
        let length = (centres[j] - centres[i]).norm();
        let far = centres[i].coords.norm().max(centres[j].coords.norm());
        FEASIBILITY_TOLERANCE * scale * (1.0 + far / length)
    }

    /// Classifies the wall-imposed elongations of the boundary-boundary edges against
    /// [`Boundary::feasibility_tolerance`]: fails with [`Error::Interpenetration`] (the most
    /// shortened edges first) when some `a_e < -tol_e`, and otherwise returns the edges the
    /// tolerance accepted although the walls shorten them (`-tol_e <= a_e < 0`), so that the
    /// result can say the tolerance was applied.
    ///
    /// # Examples
    /// ```
    /// let mut scene = granet::Scene::from_toml_str(r#"
    ///     [packing]
    ///     particles = [[0, 0, 0.5], [1, 0, 0.5], [0.5, 1, 0.5]]
    ///     [[groups]]
    ///     particles = [0]
    ///     [[groups]]
    ///     particles = [1]
    ///     translate = [-1e-15, 1.0]
    /// "#)?;
    /// let built = granet::Built::new(&scene)?;
    /// let directions = built.graph.directions(&built.packing.centres);
    /// let accepted = built.boundary.check_feasibility(&built.packing, &built.graph, &directions)?;
    /// assert_eq!((accepted[0].i, accepted[0].j), (0, 1));
    /// scene.groups[1].translate = [-1e-9, 1.0];
    /// assert!(granet::Built::new(&scene).is_err());
    /// # Ok::<(), granet::Error>(())
    /// ```
    ///
    /// # Runtime
    /// `O(E)`.
    pub fn check_feasibility(
        &self,
        packing: &Packing,
        graph: &ContactGraph,
        directions: &[Vector2<f64>],
    ) -> Result<Vec<RoundedShortening>> {
        let scale = self.motion_scale(packing.mean_radius());
        let mut bad = Vec::new();
        let mut accepted = Vec::new();
        for (e, a) in self.boundary_elongations(graph, directions) {
            if a >= 0.0 {
                continue;
            }
            let [i, j] = graph.edges()[e];
            let tolerance = self.feasibility_tolerance(&packing.centres, i, j, scale);
            if a < -tolerance {
                bad.push((i, j, a));
            } else {
                accepted.push(RoundedShortening {
                    edge: e,
                    i,
                    j,
                    elongation: a,
                    tolerance,
                });
            }
        }
        if bad.is_empty() {
            return Ok(accepted);
        }
        bad.sort_by(|x, y| x.2.total_cmp(&y.2));
        bad.truncate(20);
        Err(self.interpenetration(bad))
    }

    /// The notes for the result when [`Boundary::check_feasibility`] accepts shortened edges as
    /// zero: one line naming them (at most five) with their shortening and tolerance, or none.
    pub fn feasibility_warnings(&self, packing: &Packing, graph: &ContactGraph) -> Vec<String> {
        let directions = graph.directions(&packing.centres);
        let accepted = self
            .check_feasibility(packing, graph, &directions)
            .unwrap_or_default();
        if accepted.is_empty() {
            return Vec::new();
        }
        let listed: Vec<String> = accepted
            .iter()
            .take(5)
            .map(|r| {
                format!(
                    "({}, {}) by {:.3e} (tolerance {:.3e})",
                    r.i, r.j, -r.elongation, r.tolerance
                )
            })
            .collect();
        vec![format!(
            "boundary feasibility tolerance applied: the wall motions shorten {} boundary edge(s) \
             by no more than rounding, taken as zero: {}{}",
            accepted.len(),
            listed.join(", "),
            if accepted.len() > 5 { ", ..." } else { "" }
        )]
    }

    /// The error for edges `(i, j, a_e)` the walls shorten, with the walls named.
    fn interpenetration(&self, edges: Vec<(usize, usize, f64)>) -> Error {
        let mut walls: Vec<String> = Vec::new();
        for &(i, j, _) in &edges {
            let name = |k: usize| self.group_of[k].map_or("?", |g| self.groups[g].name.as_str());
            let (a, b) = (name(i), name(j));
            let words = if a == b {
                format!("{a} deforms")
            } else {
                format!("{a} meets {b}")
            };
            if !walls.contains(&words) {
                walls.push(words);
            }
        }
        Error::Interpenetration { edges, walls }
    }

    /// Fails with [`Error::Interpenetration`] when the walls shorten a boundary-boundary edge by
    /// more than `tolerance` (absolute, a length). [`Boundary::check_feasibility`] is the
    /// check the pipeline applies, with a tolerance per edge.
    pub fn check_interpenetration(
        &self,
        graph: &ContactGraph,
        directions: &[Vector2<f64>],
        tolerance: f64,
    ) -> Result<()> {
        let mut bad: Vec<(usize, usize, f64)> = self
            .boundary_elongations(graph, directions)
            .into_iter()
            .filter(|&(_, a)| a < -tolerance)
            .map(|(e, a)| (graph.edges()[e][0], graph.edges()[e][1], a))
            .collect();
        if bad.is_empty() {
            return Ok(());
        }
        bad.sort_by(|x, y| x.2.total_cmp(&y.2));
        bad.truncate(20);
        Err(self.interpenetration(bad))
    }

    /// Checks the invariants: every member id in range and in one group only.
    pub fn sanity_check(&self) -> Result<()> {
        for (g, group) in self.groups.iter().enumerate() {
            for &i in &group.members {
                if self.group_of.get(i) != Some(&Some(g)) {
                    return Err(Error::field(
                        format!("groups[{g}]"),
                        format!("particle {i} is not recorded in its group"),
                    ));
                }
            }
        }
        Ok(())
    }
}

fn groups_label(groups: &[Group], index: usize) -> String {
    groups[index].name.clone()
}

fn centroid(points: impl Iterator<Item = Point2<f64>>) -> Point2<f64> {
    let (mut sum, mut count) = (Vector2::zeros(), 0.0);
    for p in points {
        sum += p.coords;
        count += 1.0;
    }
    Point2::from(sum / count)
}
