//! Property-testing strategies for scenes (feature `proptest`): scenes that satisfy every
//! hypothesis of the paper by construction, and for each hypothesis scenes that violate it.
//!
//! Every strategy is a free function returning `impl Strategy<Value = Scene>` (as nalgebra's
//! `proptest` module does) and draws only bounded, finite numbers, so every scene it makes is
//! valid: [`Scene::validate`] and [`crate::Built::new`] accept it. They shrink towards small
//! lattices (`nx = ny` at the lower bound), no jitter, seed 0, the lower end of the `d` range
//! and the smallest wall motions.
//!
//! # The regular family
//! [`regular_scenes`] builds on [`crate::checks::construct::regular_scene`]: a parallelogram of
//! `nx × ny` disks on a triangular lattice whose sides are lattice lines (a regular
//! triangulation of a convex polygon), the four sides as boundary groups, interior disks
//! jittered by up to a tenth of a spacing (the triangulation stays Delaunay), δ uniform in
//! `[1/2, 1]` from a seed (generic pre-stress with probability one). The walls translate outward
//! along their normals by independent amounts (see [`RegularParams`]): every contact between
//! two walls lies along a side line or across a corner and none shortens, so `z = 0` is
//! feasible, and the gaps stay far below `min a` (A3). `d` is drawn log-uniformly from the given
//! range in units of the spacing `2a`, like the Python strategies (`granet.strategies`).
//!
//! [`hex_scenes`], [`wall_motions`] and [`prestress`] mirror the Python strategies of
//! `granet.strategies` (the hex generator in a dilatant shear box) with the same bounds.
//!
//! # One hypothesis dropped
//! [`dropping`] maps each hypothesis name of the `hypotheses` report to a strategy that breaks
//! it; [`profile`] lists what each one breaks, because some hypotheses cannot fail alone:
//!
//! | dropped | strategy | also fails, necessarily |
//! | --- | --- | --- |
//! | `triangulation` | [`pinned_interior_scenes`] | — |
//! | `sequential_triangles` | [`pendant_scenes`] | `triangulation`, `delaunay`; `cell_connected` undecided |
//! | `boundary_adjacency` | [`loose_wall_scenes`] | — |
//! | `cell_connected`, `anchored` | [`pinned_triangle_scenes`] | `boundary_adjacency` (and each other) |
//! | `full_rank` | [`hinge_scenes`] | `sequential_triangles`, `triangulation`, `delaunay`, `boundary_adjacency`, `anchored`, `generic_prestress`; `cell_connected` and `a1_unconstrained_infeasible` undecided |
//! | `a1_unconstrained_infeasible` | [`weak_prestress_scenes`] | — |
//! | `a1_feasible` | [`squeezed_scenes`] | — |
//! | `a3_gaps` | [`wide_gap_scenes`] | — |
//! | `generic_prestress` | [`uniform_lattice_scenes`] | — |
//! | `delaunay` | [`flipped_edge_scenes`] | — |
//!
//! Why some cannot fail alone: a triangulation of a convex polygon is always built by
//! sequential triangles, so breaking (i) breaks `triangulation` (and leaves `cell_connected`,
//! which is decided on a triangulation, undecided); rank `R < 2n` cannot happen in a
//! triangulation with two boundary particles (see [`hinge_scenes`]) and implies that Γ_max
//! fails (Prop. 4.3); and in a triangulation with non-degenerate triangles a set of interior
//! vertices that Γ_max cannot place touches the outer face: an extreme vertex of the set sees
//! more than a half-turn of placed neighbours otherwise. Where it touches the boundary, (ii)
//! fails. The tests in
//! `tests/properties.rs` check each row of the table on random draws.

use std::ops::RangeInclusive;

use proptest::prelude::*;

use crate::checks::construct::{regular_scene, MAX_JITTER, WALL_MOTION};
use crate::checks::Hypothesis;
use crate::model::scene::{
    ContactsSpec, Delta, Effects, GroupSpec, ModelSpec, Outputs, Scene, ShearBox, SolveSettings,
};

/// The names of the hypotheses, as in the `hypotheses` report and `granet fuzz --drop`.
pub const HYPOTHESES: [&str; 11] = {
    let mut names = [""; 11];
    let mut k = 0;
    while k < names.len() {
        names[k] = Hypothesis::PAPER[k].word();
        k += 1;
    }
    names
};

/// The radii the strategies draw from (powers of two, so lattice coordinates stay exact).
pub const RADII: [f64; 3] = [0.25, 0.5, 1.0];

/// Shear over lift of the top wall in [`uniform_lattice_scenes`].
const SHEAR: std::ops::RangeInclusive<f64> = 1.2..=1.7;

/// The parameters of one scene of the regular family (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct RegularParams {
    /// Disks along the bottom side.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// The radius `a`.
    pub radius: f64,
    /// Jitter of the interior disks, a fraction of the spacing, in `[0, MAX_JITTER]`.
    pub jitter: f64,
    /// Seed of the jitter and of δ.
    pub seed: u64,
    /// `d` in units of the spacing `2a`.
    pub d: f64,
    /// Outward normal translation of the bottom, top, left and right walls, in units of
    /// `WALL_MOTION × a`.
    pub walls: [f64; 4],
}

impl RegularParams {
    /// The scene: [`regular_scene`] with these walls.
    ///
    /// # Panics
    /// When the parameters are outside the bounds the strategies draw from (`nx, ny >= 3`, a
    /// finite positive radius and `d`, jitter in `[0, MAX_JITTER]`).
    pub fn scene(&self) -> Scene {
        let mut scene = regular_scene(
            self.nx,
            self.ny,
            self.radius,
            self.jitter,
            self.seed,
            self.d * 2.0 * self.radius,
        )
        .expect("the strategies draw valid lattice parameters");
        let e = WALL_MOTION * self.radius;
        let [b, t, l, r] = self.walls.map(|f| f * e);
        let n = side_normal(&scene, self.nx);
        scene.groups[0].translate = [0.0, -b];
        scene.groups[1].translate = [0.0, t];
        scene.groups[2].translate = [-n[0] * l, -n[1] * l];
        scene.groups[3].translate = [n[0] * r, n[1] * r];
        scene.name = Some(format!(
            "regular {}x{} a={} jitter={:.4} seed={} d={:.3e}",
            self.nx, self.ny, self.radius, self.jitter, self.seed, self.d
        ));
        scene
    }

    /// The particle id of lattice site `(i, j)` (column `i`, row `j`).
    pub fn id(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }
}

/// The unit outward normal of the right side of a regular scene, `(h, -a) / 2a` from the lattice
/// vector `(a, h)` of site `(0, 1)`, so that a wall moving along it keeps the contacts along the
/// side line at their length up to rounding (`h` is `a √3` rounded to 26 bits, not `a √3`).
fn side_normal(scene: &Scene, nx: usize) -> [f64; 2] {
    let p = scene
        .packing
        .particles
        .as_ref()
        .expect("explicit particles");
    let (a, h) = (p[nx][0] - p[0][0], p[nx][1] - p[0][1]);
    let norm = a.hypot(h);
    [h / norm, -a / norm]
}

/// `10^x` for `x` uniform in `[log10 lo, log10 hi]`.
///
/// # Panics
/// Unless `0 < lo <= hi < inf`.
fn log_uniform(range: RangeInclusive<f64>) -> BoxedStrategy<f64> {
    let (lo, hi) = (*range.start(), *range.end());
    assert!(
        lo > 0.0 && lo <= hi && hi.is_finite(),
        "log-uniform range must satisfy 0 < lo <= hi < inf, got {lo}..={hi}"
    );
    if lo == hi {
        return Just(lo).boxed();
    }
    (lo.log10()..=hi.log10())
        .prop_map(move |x| 10f64.powf(x).clamp(lo, hi))
        .boxed()
}

/// Parameters of the regular family: `nx, ny` in `[min_side, max_side]`, a radius from
/// [`RADII`], jitter 0 or in `[1e-3, MAX_JITTER]`, any 32-bit seed, `d` log-uniform in `d`
/// (units of the spacing) and wall motions in `[0.1, 2] × WALL_MOTION × a`.
///
/// # Panics
/// When `min_side < 3`, `min_side > max_side` or the `d` range is not positive and finite.
///
/// # Examples
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
///
/// let mut runner = TestRunner::deterministic();
/// let p = granet::strategies::regular_params(3, 6, 1e5..=1e6)
///     .new_tree(&mut runner)
///     .unwrap()
///     .current();
/// assert!((3..=6).contains(&p.nx) && (1e5..=1e6).contains(&p.d));
/// ```
pub fn regular_params(
    min_side: usize,
    max_side: usize,
    d: RangeInclusive<f64>,
) -> impl Strategy<Value = RegularParams> {
    assert!(
        (3..=max_side).contains(&min_side),
        "need 3 <= min_side <= max_side, got {min_side}..={max_side}"
    );
    let walls = [0.1..=2.0f64, 0.1..=2.0, 0.1..=2.0, 0.1..=2.0];
    (
        min_side..=max_side,
        min_side..=max_side,
        prop::sample::select(RADII.to_vec()),
        prop_oneof![Just(0.0), 1e-3..=MAX_JITTER],
        any::<u32>(),
        log_uniform(d),
        walls,
    )
        .prop_map(|(nx, ny, radius, jitter, seed, d, walls)| RegularParams {
            nx,
            ny,
            radius,
            jitter,
            seed: u64::from(seed),
            d,
            walls,
        })
}

/// Scenes that satisfy every hypothesis by construction (the regular family of the module
/// docs), `nx, ny` in `[3, max_side]`, `d` log-uniform in `d` in units of the spacing. With `d`
/// large against the wall motion (`1e2` spacings is plenty for A1) every hypothesis holds.
///
/// # Panics
/// When `max_side < 3` or the `d` range is not positive and finite.
///
/// # Examples
/// ```
/// use proptest::prelude::*;
///
/// proptest!(ProptestConfig::with_cases(3), |(scene in granet::strategies::regular_scenes(5, 1e5..=1e7))| {
///     let report = granet::check(&scene).unwrap();
///     prop_assert!(report.hypotheses.unwrap().values().all(|c| c.holds == Some(true)));
/// });
/// ```
pub fn regular_scenes(max_side: usize, d: RangeInclusive<f64>) -> impl Strategy<Value = Scene> {
    regular_params(3, max_side, d).prop_map(|p| p.scene())
}

/// The top wall's translation `(shear, lift)` of the shear box, in units of the spacing:
/// `lift` in `[1e-3 max_motion, max_motion]` and `|shear| <= lift`, which never shortens a
/// contact between two walls (as `granet.strategies.wall_motions` in Python).
///
/// # Panics
/// Unless `max_motion` is finite and positive.
///
/// # Examples
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// let mut runner = proptest::test_runner::TestRunner::deterministic();
/// let (shear, lift) = granet::strategies::wall_motions(0.05)
///     .new_tree(&mut runner).unwrap().current();
/// assert!(shear.abs() <= lift && lift <= 0.05);
/// ```
pub fn wall_motions(max_motion: f64) -> impl Strategy<Value = (f64, f64)> {
    assert!(
        max_motion.is_finite() && max_motion > 0.0,
        "max_motion must be finite and positive, got {max_motion}"
    );
    (max_motion * 1e-3..=max_motion, -1.0..=1.0f64).prop_map(|(lift, ratio)| (ratio * lift, lift))
}

/// `(d, δ)`: `d` log-uniform in `d`, δ either one number in `[1/2, 1]` or uniform draws in
/// `[lo, hi]` with `1/2 <= lo <= hi <= 1` from a seed (as `granet.strategies.prestress`).
///
/// # Panics
/// Unless `0 < lo <= hi < inf`.
///
/// # Examples
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// let mut runner = proptest::test_runner::TestRunner::deterministic();
/// let (d, _delta) = granet::strategies::prestress(1e2..=1e8)
///     .new_tree(&mut runner).unwrap().current();
/// assert!((1e2..=1e8).contains(&d));
/// ```
pub fn prestress(d: RangeInclusive<f64>) -> impl Strategy<Value = (f64, Delta)> {
    let delta = prop_oneof![
        (0.5..=1.0f64).prop_map(Delta::Constant),
        (0.5..=1.0f64, 0.0..=1.0f64, any::<u32>()).prop_map(|(lo, t, seed)| Delta::Uniform {
            uniform: [lo, (lo + t * (1.0 - lo)).min(1.0)],
            seed: u64::from(seed),
        }),
    ];
    (log_uniform(d), delta)
}

/// Jittered hexagonal packings (the `hex` generator) in the dilatant shear box, as
/// `granet.strategies.hex_scenes` in Python: `nx, ny` in `[min_side, max_side]`, jitter 0 or in
/// `[1e-3, max_jitter]` of a spacing, any 32-bit seed, a radius of 0.1, 0.5, 1 or 10; bottom
/// wall fixed, top wall moved by [`wall_motions`]`(0.05)`, side walls by half of it, all in
/// units of the spacing; [`prestress`] with `d` in spacings; contacts by the Delaunay rule.
/// These scenes break (ii), A3 and `triangulation` (see [`crate::checks::construct`]), so the
/// theorem is not promised on them; every solve is.
///
/// # Panics
/// When `min_side < 3`, `min_side > max_side`, `max_jitter` is outside `[1e-3, 0.1]` or the `d`
/// range is not positive and finite.
///
/// # Examples
/// ```
/// use proptest::prelude::*;
///
/// proptest!(ProptestConfig::with_cases(3), |(scene in granet::strategies::hex_scenes(3, 5, 0.1, 1e2..=1e8))| {
///     let report = granet::run(&scene).unwrap();
///     prop_assert_eq!(report.status, granet::solver::Status::Optimal);
/// });
/// ```
pub fn hex_scenes(
    min_side: usize,
    max_side: usize,
    max_jitter: f64,
    d: RangeInclusive<f64>,
) -> impl Strategy<Value = Scene> {
    assert!(
        (3..=max_side).contains(&min_side),
        "need 3 <= min_side <= max_side, got {min_side}..={max_side}"
    );
    assert!(
        (1e-3..=0.1).contains(&max_jitter),
        "max_jitter must lie in [1e-3, 0.1], got {max_jitter}"
    );
    (
        min_side..=max_side,
        min_side..=max_side,
        prop::sample::select(vec![0.1, 0.5, 1.0, 10.0]),
        prop_oneof![Just(0.0), 1e-3..=max_jitter],
        any::<u32>(),
        wall_motions(0.05),
        prestress(d),
    )
        .prop_map(
            |(nx, ny, radius, jitter, seed, (shear, lift), (d, delta))| {
                let spacing = 2.0 * radius;
                let shear_box = ShearBox {
                    nx,
                    ny,
                    radius,
                    jitter,
                    seed: u64::from(seed),
                    polydispersity: 0.0,
                    shear: shear * spacing,
                    lift: lift * spacing,
                };
                Scene {
                    name: Some(format!("hex {nx}x{ny} seed {seed}")),
                    packing: shear_box.packing(),
                    contacts: ContactsSpec::default(),
                    groups: shear_box.groups(),
                    model: ModelSpec {
                        d: d * spacing,
                        delta,
                    },
                    effects: Effects::default(),
                    solve: SolveSettings::default(),
                    outputs: Outputs::default(),
                }
            },
        )
}

/// Breaks `triangulation` only: a regular scene in which the interior disk next to an acute
/// corner (site `(1, 1)` or `(nx - 2, ny - 2)`) is pinned as a boundary group of its own that
/// does not move. A boundary particle then lies inside the polygon, off the outer face (as in
/// the hex generator's indented rows). Its interior neighbours each keep two non-collinear
/// boundary neighbours, so (ii) still holds; `nx, ny >= 4` keep an interior.
///
/// # Examples
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// let mut runner = proptest::test_runner::TestRunner::deterministic();
/// let scene = granet::strategies::pinned_interior_scenes(6, 1e5..=1e6)
///     .new_tree(&mut runner).unwrap().current();
/// let h = granet::check(&scene).unwrap().hypotheses.unwrap();
/// assert_eq!(h["triangulation"].holds, Some(false));
/// assert_eq!(h["boundary_adjacency"].holds, Some(true));
/// ```
pub fn pinned_interior_scenes(
    max_side: usize,
    d: RangeInclusive<f64>,
) -> impl Strategy<Value = Scene> {
    (regular_params(4, max_side.max(4), d), any::<bool>()).prop_map(|(p, far)| {
        let mut scene = p.scene();
        let site = if far {
            p.id(p.nx - 2, p.ny - 2)
        } else {
            p.id(1, 1)
        };
        scene.groups.push(group("pinned", vec![site], [0.0, 0.0]));
        scene.name = Some(format!("{} + pinned interior {site}", name(&scene)));
        scene
    })
}

/// Breaks `sequential_triangles` (and with it `triangulation` and `delaunay`): a regular scene
/// with one more disk, at `(-2a, 0)` just left of the bottom-left corner, joined to the corner
/// by a single edge and moving with the bottom wall. The pendant edge lies in no triangle, so
/// Γ cannot be built by adding triangles (Def. 4.2(i)); the Delaunay graph would join the new
/// disk to more neighbours.
///
/// # Examples
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// let mut runner = proptest::test_runner::TestRunner::deterministic();
/// let scene = granet::strategies::pendant_scenes(5, 1e5..=1e6)
///     .new_tree(&mut runner).unwrap().current();
/// let h = granet::check(&scene).unwrap().hypotheses.unwrap();
/// assert_eq!(h["sequential_triangles"].holds, Some(false));
/// assert_eq!(h["anchored"].holds, Some(true));
/// ```
pub fn pendant_scenes(max_side: usize, d: RangeInclusive<f64>) -> impl Strategy<Value = Scene> {
    regular_params(3, max_side, d).prop_map(|p| {
        let mut scene = p.scene();
        let particles = scene
            .packing
            .particles
            .as_mut()
            .expect("explicit particles");
        let a = particles[0][2];
        let new = particles.len();
        particles.push([-2.0 * a, 0.0, a]);
        scene
            .contacts
            .edges
            .as_mut()
            .expect("explicit edges")
            .push([0, new]);
        scene.groups[0]
            .particles
            .as_mut()
            .expect("listed ids")
            .push(new);
        scene.name = Some(format!("{} + pendant {new}", name(&scene)));
        scene
    })
}

/// Breaks `boundary_adjacency` (Def. 4.2(ii)) only: a regular scene (`ny >= 4`) in which one
/// left-wall disk `(0, j)`, `2 <= j <= ny - 2`, leaves its wall and becomes free. It stays on
/// the outer face, and its boundary neighbours `(0, j ± 1)` lie on one line through it (for
/// `j < ny - 2` the interior disk `(1, j)` keeps a single boundary neighbour too). Γ_max still
/// places it from the interior, so `anchored` and `full_rank` hold.
///
/// # Examples
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// let mut runner = proptest::test_runner::TestRunner::deterministic();
/// let scene = granet::strategies::loose_wall_scenes(6, 1e5..=1e6)
///     .new_tree(&mut runner).unwrap().current();
/// let h = granet::check(&scene).unwrap().hypotheses.unwrap();
/// assert_eq!(h["boundary_adjacency"].holds, Some(false));
/// assert_eq!(h["anchored"].holds, Some(true));
/// ```
pub fn loose_wall_scenes(max_side: usize, d: RangeInclusive<f64>) -> impl Strategy<Value = Scene> {
    (
        regular_params(4, max_side.max(4), d),
        any::<prop::sample::Index>(),
    )
        .prop_map(|(p, k)| {
            let mut scene = p.scene();
            let j = 2 + k.index(p.ny - 3);
            let site = p.id(0, j);
            let left = scene.groups[2].particles.as_mut().expect("listed ids");
            left.retain(|&i| i != site);
            if left.is_empty() {
                scene.groups.remove(2);
            }
            scene.name = Some(format!("{} + loose wall disk {site}", name(&scene)));
            scene
        })
}

/// The parameters of the paper's Fig. 3c family: a boundary triangle `A B C` whose corners are
/// three boundary groups, subdivided by one free disk on each side into four triangles.
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleParams {
    /// The radius `a`; `A = (0, 0)`, `B = (4a, 0)`.
    pub radius: f64,
    /// `C = (cx a / 4, cy a / 4)`, `cx` in `[6, 10]`, `cy` in `[12, 16]`: an acute triangle.
    pub apex: [u8; 2],
    /// Where the free disks sit on `AB`, `BC`, `CA`, in eighths of the side, in `[3, 5]`.
    pub eighths: [u8; 3],
    /// Outward translation of each corner (from the centroid), in `WALL_MOTION × a`.
    pub walls: [f64; 3],
    /// Seed of δ.
    pub seed: u64,
    /// `d` in units of `2a`.
    pub d: f64,
}

impl TriangleParams {
    fn corners(&self) -> [[f64; 2]; 3] {
        let a = self.radius;
        [
            [0.0, 0.0],
            [4.0 * a, 0.0],
            [
                f64::from(self.apex[0]) * a / 4.0,
                f64::from(self.apex[1]) * a / 4.0,
            ],
        ]
    }

    /// The scene: particles `A, B, C, p (on AB), q (on BC), r (on CA)`, the nine edges of the
    /// subdivision, explicit; every coordinate is a short dyadic number, so the free disks lie
    /// exactly on the sides for the exact predicates.
    pub fn scene(&self) -> Scene {
        let a = self.radius;
        let corners = self.corners();
        let on = |k: usize| {
            let (p, q) = (corners[k], corners[(k + 1) % 3]);
            let t = f64::from(self.eighths[k]) / 8.0;
            [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]
        };
        let points = [corners[0], corners[1], corners[2], on(0), on(1), on(2)];
        let particles = points.iter().map(|p| [p[0], p[1], a]).collect();
        // p = 3 on AB, q = 4 on BC, r = 5 on CA.
        let edges = vec![
            [0, 3],
            [1, 3],
            [1, 4],
            [2, 4],
            [0, 5],
            [2, 5],
            [3, 4],
            [4, 5],
            [3, 5],
        ];
        let g = [
            (corners[0][0] + corners[1][0] + corners[2][0]) / 3.0,
            (corners[0][1] + corners[1][1] + corners[2][1]) / 3.0,
        ];
        let groups = ["A", "B", "C"]
            .iter()
            .enumerate()
            .map(|(k, label)| {
                let (dx, dy) = (corners[k][0] - g[0], corners[k][1] - g[1]);
                let s = self.walls[k] * WALL_MOTION * a / dx.hypot(dy);
                group(label, vec![k], [s * dx, s * dy])
            })
            .collect();
        let mut scene = crate::checks::construct::explicit_scene(
            particles,
            edges,
            groups,
            self.d * 2.0 * a,
            crate::checks::construct::uniform_delta(self.seed),
        );
        scene.outputs.hypotheses = true;
        scene.name = Some(format!(
            "triangle a={} apex={:?} eighths={:?} seed={} d={:.3e}",
            self.radius, self.apex, self.eighths, self.seed, self.d
        ));
        scene
    }
}

/// Breaks `anchored` and `cell_connected`, and with them `boundary_adjacency`: the paper's
/// Fig. 3c, with the free disks anywhere from 3/8 to 5/8 along the sides. Each free disk joins
/// the boundary by two collinear edges only, so Γ_max places none, `X = {p, q, r}` witnesses
/// Def. 4.1, and (ii) fails. The inner triangle still cannot move (a rigid motion whose velocity
/// at each free disk is normal to its side would turn about a point on all three side lines),
/// so `full_rank` holds.
///
/// # Examples
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// let mut runner = proptest::test_runner::TestRunner::deterministic();
/// let scene = granet::strategies::pinned_triangle_scenes(1e5..=1e6)
///     .new_tree(&mut runner).unwrap().current();
/// let h = granet::check(&scene).unwrap().hypotheses.unwrap();
/// assert_eq!(h["anchored"].holds, Some(false));
/// assert_eq!(h["full_rank"].holds, Some(true));
/// ```
pub fn pinned_triangle_scenes(d: RangeInclusive<f64>) -> impl Strategy<Value = Scene> {
    (
        prop::sample::select(RADII.to_vec()),
        (6u8..=10, 12u8..=16),
        [3u8..=5, 3u8..=5, 3u8..=5],
        [0.1..=2.0f64, 0.1..=2.0, 0.1..=2.0],
        any::<u32>(),
        log_uniform(d),
    )
        .prop_map(|(radius, apex, eighths, walls, seed, d)| {
            TriangleParams {
                radius,
                apex: [apex.0, apex.1],
                eighths,
                walls,
                seed: u64::from(seed),
                d,
            }
            .scene()
        })
}

/// Breaks `full_rank`, and necessarily more: a regular scene with one more free disk at the
/// midpoint of a contact `(i, 0)–(i + 1, 0)` of the bottom wall, the contact replaced by the
/// two collinear ones through the new disk (a hinge). Nothing resists its motion normal to
/// the wall: rank `R = 2n - 1`. It cannot be done inside a triangulation: in one built by
/// sequential triangles every new vertex joins two non-collinear edges, so with two boundary
/// particles held the framework is infinitesimally rigid. So `sequential_triangles`,
/// `triangulation` (a face with a straight angle), `delaunay`, `boundary_adjacency` (the hinge
/// touches two collinear boundary disks), `anchored` and `generic_prestress` (its `v` lies
/// along its two edges) fail too, and `cell_connected` (which
/// needs a triangulation) and `a1_unconstrained_infeasible` (the unconstrained minimizer is not
/// unique) are undecided.
///
/// # Examples
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// let mut runner = proptest::test_runner::TestRunner::deterministic();
/// let scene = granet::strategies::hinge_scenes(5, 1e5..=1e6)
///     .new_tree(&mut runner).unwrap().current();
/// let h = granet::check(&scene).unwrap().hypotheses.unwrap();
/// assert_eq!(h["full_rank"].holds, Some(false));
/// ```
pub fn hinge_scenes(max_side: usize, d: RangeInclusive<f64>) -> impl Strategy<Value = Scene> {
    (regular_params(3, max_side, d), any::<prop::sample::Index>()).prop_map(|(p, k)| {
        let mut scene = p.scene();
        let i = k.index(p.nx - 1);
        let (u, v) = (p.id(i, 0), p.id(i + 1, 0));
        let particles = scene
            .packing
            .particles
            .as_mut()
            .expect("explicit particles");
        let (x, y) = (particles[u], particles[v]);
        let hinge = particles.len();
        particles.push([0.5 * (x[0] + y[0]), 0.5 * (x[1] + y[1]), x[2]]);
        let edges = scene.contacts.edges.as_mut().expect("explicit edges");
        edges.retain(|e| *e != [u, v]);
        edges.push([u, hinge]);
        edges.push([v, hinge]);
        scene.name = Some(format!("{} + hinge {hinge} on ({u}, {v})", name(&scene)));
        scene
    })
}

/// Breaks `a1_unconstrained_infeasible` only: a regular scene with all four walls moving out
/// by the same amount and a pre-stress `d` of `1e-10..1e-8` spacings, far below the wall
/// motion. The spring network alone then stretches every contact: the constraints are
/// inactive and the unconstrained minimizer is the solution.
///
/// # Examples
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// let mut runner = proptest::test_runner::TestRunner::deterministic();
/// let scene = granet::strategies::weak_prestress_scenes(5)
///     .new_tree(&mut runner).unwrap().current();
/// let h = granet::check(&scene).unwrap().hypotheses.unwrap();
/// assert_eq!(h["a1_unconstrained_infeasible"].holds, Some(false));
/// ```
pub fn weak_prestress_scenes(max_side: usize) -> impl Strategy<Value = Scene> {
    (regular_params(3, max_side, 1e-10..=1e-8), 0.5..=2.0f64).prop_map(|(mut p, f)| {
        p.walls = [f; 4];
        p.scene()
    })
}

/// Breaks `a1_feasible` only: a regular scene (`ny >= 5`) whose left wall is split in three
/// groups: its two end disks stay, its middle part `(0, 2..=ny - 3)` moves inward along the
/// side's normal, and the other walls stay. The moving disks touch the rest of the boundary
/// only along the side line, so no contact between walls shortens (to first order), but the
/// polygon loses area; every triangle of the lattice is acute, so a triangle whose sides do
/// not shorten does not lose area, and no interior motion is feasible.
///
/// # Examples
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// let mut runner = proptest::test_runner::TestRunner::deterministic();
/// let scene = granet::strategies::squeezed_scenes(6, 1e5..=1e6)
///     .new_tree(&mut runner).unwrap().current();
/// let h = granet::check(&scene).unwrap().hypotheses.unwrap();
/// assert_eq!(h["a1_feasible"].holds, Some(false));
/// ```
pub fn squeezed_scenes(max_side: usize, d: RangeInclusive<f64>) -> impl Strategy<Value = Scene> {
    (regular_params(5, max_side.max(5), d), 0.5..=2.0f64).prop_map(|(p, f)| {
        let mut scene = p.scene();
        let (lower, upper) = (p.id(0, 1), p.id(0, p.ny - 2));
        let e = f * WALL_MOTION * p.radius;
        for g in scene.groups.iter_mut() {
            g.translate = [0.0, 0.0];
        }
        let n = side_normal(&scene, p.nx);
        let middle: Vec<usize> = (2..=p.ny - 3).map(|j| p.id(0, j)).collect();
        scene.groups[2] = group("left-middle", middle, [n[0] * e, n[1] * e]);
        scene
            .groups
            .push(group("left-ends", vec![lower, upper], [0.0, 0.0]));
        scene.name = Some(format!("{} squeezed from the left", name(&scene)));
        scene
    })
}

/// Breaks `a3_gaps` only: a regular scene whose top wall moves out by `1.5..3` radii instead of
/// a percent of one, opening gaps wider than `min a` between the top row and the side walls
/// (the contact across each top corner lengthens by `√3/2` of the motion). Every other
/// hypothesis holds; `d` is in units of the spacing as usual.
///
/// # Examples
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// let mut runner = proptest::test_runner::TestRunner::deterministic();
/// let scene = granet::strategies::wide_gap_scenes(5, 1e5..=1e6)
///     .new_tree(&mut runner).unwrap().current();
/// let h = granet::check(&scene).unwrap().hypotheses.unwrap();
/// assert_eq!(h["a3_gaps"].holds, Some(false));
/// ```
pub fn wide_gap_scenes(max_side: usize, d: RangeInclusive<f64>) -> impl Strategy<Value = Scene> {
    (regular_params(3, max_side, d), 1.5..=3.0f64).prop_map(|(p, g)| {
        let mut scene = p.scene();
        scene.groups[1].translate = [0.0, g * p.radius];
        scene.name = Some(format!("{} + top wall out by {g:.3} a", name(&scene)));
        scene
    })
}

/// Breaks `generic_prestress` only: the uniform-δ perfect lattice, the paper's non-generic
/// example. No jitter and one δ in `[1/2, 1]` on every edge: every interior disk has a full
/// hexagonal star of equal pre-stress, so `v_i = Σ_j δ_ij q_ij = 0` (eq. (5.16)).
///
/// # Examples
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// let mut runner = proptest::test_runner::TestRunner::deterministic();
/// let scene = granet::strategies::uniform_lattice_scenes(5, 1e5..=1e6)
///     .new_tree(&mut runner).unwrap().current();
/// let h = granet::check(&scene).unwrap().hypotheses.unwrap();
/// assert_eq!(h["generic_prestress"].holds, Some(false));
/// ```
pub fn uniform_lattice_scenes(
    max_side: usize,
    d: RangeInclusive<f64>,
) -> impl Strategy<Value = Scene> {
    (regular_params(3, max_side, d), 0.5..=1.0f64, SHEAR.clone()).prop_map(|(mut p, delta, r)| {
        p.jitter = 0.0;
        let mut scene = p.scene();
        scene.model.delta = Delta::Constant(delta);
        let lift = p.walls[1] * WALL_MOTION * p.radius;
        for g in scene.groups.iter_mut() {
            g.translate = [0.0, 0.0];
        }
        scene.groups[1].translate = [r * lift, lift];
        scene.name = Some(format!("{} uniform delta {delta:.4}", name(&scene)));
        scene
    })
}

/// Breaks `delaunay` only: a regular scene (`nx, ny >= 5`) with one edge flipped. The edge
/// `(i, j)–(i + 1, j)` between two interior rows, its four quadrilateral corners interior, is
/// replaced by the other diagonal `(i, j + 1)–(i + 1, j - 1)`. Γ stays a triangulation of the
/// same polygon with the same boundary contacts, but the opposite angles of the flipped pair
/// sum to about 240° > 180°: not Delaunay.
///
/// # Examples
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// let mut runner = proptest::test_runner::TestRunner::deterministic();
/// let scene = granet::strategies::flipped_edge_scenes(6, 1e5..=1e6)
///     .new_tree(&mut runner).unwrap().current();
/// let h = granet::check(&scene).unwrap().hypotheses.unwrap();
/// assert_eq!(h["delaunay"].holds, Some(false));
/// assert_eq!(h["triangulation"].holds, Some(true));
/// ```
pub fn flipped_edge_scenes(
    max_side: usize,
    d: RangeInclusive<f64>,
) -> impl Strategy<Value = Scene> {
    (
        regular_params(5, max_side.max(5), d),
        any::<prop::sample::Index>(),
        any::<prop::sample::Index>(),
    )
        .prop_map(|(p, ki, kj)| {
            let mut scene = p.scene();
            let i = 1 + ki.index(p.nx - 3);
            let j = 2 + kj.index(p.ny - 4);
            let old = [p.id(i, j), p.id(i + 1, j)];
            let (u, v) = (p.id(i, j + 1), p.id(i + 1, j - 1));
            let edges = scene.contacts.edges.as_mut().expect("explicit edges");
            let k = edges
                .iter()
                .position(|e| *e == old)
                .expect("the lattice has this edge");
            edges[k] = [u.min(v), u.max(v)];
            scene.name = Some(format!("{} + flipped {old:?}", name(&scene)));
            scene
        })
}

/// The strategy that breaks `hypothesis` (a name of [`HYPOTHESES`]), or `None` for an unknown
/// name. `max_side` bounds the lattices, `d` is the pre-stress range in units of the spacing
/// (ignored by `a1_unconstrained_infeasible`, which needs a small `d`).
///
/// # Examples
/// ```
/// assert!(granet::strategies::dropping("a3_gaps", 6, 1e5..=1e6).is_some());
/// assert!(granet::strategies::dropping("a2", 6, 1e5..=1e6).is_none());
/// ```
pub fn dropping(
    hypothesis: &str,
    max_side: usize,
    d: RangeInclusive<f64>,
) -> Option<BoxedStrategy<Scene>> {
    Some(match hypothesis {
        "triangulation" => pinned_interior_scenes(max_side, d).boxed(),
        "sequential_triangles" => pendant_scenes(max_side, d).boxed(),
        "boundary_adjacency" => loose_wall_scenes(max_side, d).boxed(),
        "cell_connected" | "anchored" => pinned_triangle_scenes(d).boxed(),
        "full_rank" => hinge_scenes(max_side, d).boxed(),
        "a1_unconstrained_infeasible" => weak_prestress_scenes(max_side).boxed(),
        "a1_feasible" => squeezed_scenes(max_side, d).boxed(),
        "a3_gaps" => wide_gap_scenes(max_side, d).boxed(),
        "generic_prestress" => uniform_lattice_scenes(max_side, d).boxed(),
        "delaunay" => flipped_edge_scenes(max_side, d).boxed(),
        _ => return None,
    })
}

/// What the strategy of [`dropping`] breaks: the hypotheses it makes false (the dropped one
/// first) and those it leaves undecided; every other hypothesis holds on its scenes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Profile {
    /// The hypotheses that fail, the dropped one first.
    pub fails: &'static [&'static str],
    /// The hypotheses that are undecided (`null`).
    pub undecided: &'static [&'static str],
}

/// The [`Profile`] of the strategy of [`dropping`]`(hypothesis)`, or `None` for an unknown
/// name (the table of the module docs).
///
/// # Examples
/// ```
/// let p = granet::strategies::profile("sequential_triangles").unwrap();
/// assert_eq!(p.fails, ["sequential_triangles", "triangulation", "delaunay"]);
/// assert_eq!(p.undecided, ["cell_connected"]);
/// ```
pub fn profile(hypothesis: &str) -> Option<Profile> {
    let (fails, undecided): (&'static [&'static str], &'static [&'static str]) = match hypothesis {
        "triangulation" => (&["triangulation"], &[]),
        "sequential_triangles" => (
            &["sequential_triangles", "triangulation", "delaunay"],
            &["cell_connected"],
        ),
        "boundary_adjacency" => (&["boundary_adjacency"], &[]),
        "cell_connected" => (&["cell_connected", "anchored", "boundary_adjacency"], &[]),
        "anchored" => (&["anchored", "cell_connected", "boundary_adjacency"], &[]),
        "full_rank" => (
            &[
                "full_rank",
                "sequential_triangles",
                "triangulation",
                "delaunay",
                "boundary_adjacency",
                "anchored",
                "generic_prestress",
            ],
            &["cell_connected", "a1_unconstrained_infeasible"],
        ),
        "a1_unconstrained_infeasible" => (&["a1_unconstrained_infeasible"], &[]),
        "a1_feasible" => (&["a1_feasible"], &[]),
        "a3_gaps" => (&["a3_gaps"], &[]),
        "generic_prestress" => (&["generic_prestress"], &[]),
        "delaunay" => (&["delaunay"], &[]),
        _ => return None,
    };
    Some(Profile { fails, undecided })
}

fn group(name: &str, ids: Vec<usize>, translate: [f64; 2]) -> GroupSpec {
    GroupSpec {
        name: Some(name.to_string()),
        particles: Some(ids),
        side: None,
        translate,
        rotate: 0.0,
        about: None,
    }
}

fn name(scene: &Scene) -> String {
    scene.name.clone().unwrap_or_default()
}
