//! Scenes that satisfy every hypothesis by construction, and what the other scenes satisfy.
//!
//! # Which scenes satisfy which hypotheses
//! Measured with `granet check` / [`super::hypotheses`] (the tests in `tests/checks.rs` pin
//! these facts down):
//!
//! - **[`regular_scene`]** (this module): every hypothesis holds — `triangulation`,
//!   `delaunay`, `sequential_triangles`, `boundary_adjacency`, `cell_connected` (exact search
//!   up to its size limit; beyond it `null`), `anchored`, `full_rank`, both halves of A1 for
//!   `d` large against the wall motion (the default `d = 1e4` is), `a3_gaps` and
//!   `generic_prestress` (random δ; with a constant δ the perfect lattice is *not* generic).
//! - **The hex generator** (`generator = { kind = "hex", ... }`, a rectangle of rows offset by
//!   half a spacing) with walls `side = "bottom" | "top" | "left" | "right"`:
//!   - (ii) `boundary_adjacency` fails: rows offset by half a spacing leave the disk next to a
//!     side wall touching a single boundary particle (the end disk of its own row) in every
//!     other row — odd rows on the left, even rows on the right — its other neighbours being
//!     interior.
//!   - `a3_gaps` fails even before the walls move: the Delaunay graph joins the outermost
//!     disks of every other row along the hull, across the indented disk between them — gaps of
//!     about `1.46 a` (perfect lattice) > `min a`, and with jitter long hull slivers join
//!     boundary disks further apart still.
//!   - `triangulation` fails for the same reason: the indented first (or last) disks of the
//!     side walls are boundary particles inside the hull, not on the outer face (the graph
//!     itself is a triangulation of a convex polygon).
//!   - `delaunay` and `sequential_triangles` hold (Γ is the Delaunay triangulation); `anchored`
//!     and `full_rank` hold (every row's end disks anchor their neighbours); `cell_connected`
//!     holds (exact search, measured up to 1000 × 1000); A1 and `generic_prestress` depend on
//!     the walls and on δ (random δ is generic; `delta = 1.0` on `jitter = 0` is not).
//! - **The default scene** (`granet run` without a scene: a 16 × 16 jittered hex shear box)
//!   inherits the hex generator's violations: `boundary_adjacency`, `a3_gaps` and
//!   `triangulation` fail, the others hold (A1 included: its walls dilate the box).

use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::model::scene::{
    ContactRule, ContactsSpec, Delta, Effects, GroupSpec, ModelSpec, Outputs, PackingSpec, Scene,
    SolveSettings,
};

/// The wall motion of [`regular_scene`], as a fraction of the radius.
pub const WALL_MOTION: f64 = 0.01;

/// The largest jitter [`regular_scene`] accepts (a fraction of the spacing): below it the
/// lattice triangulation stays the Delaunay triangulation.
pub const MAX_JITTER: f64 = 0.1;

/// A scene that satisfies every hypothesis of the paper by construction: a parallelogram of
/// `nx × ny` disks of radius `radius` on a triangular lattice, whose four sides are lattice
/// lines.
///
/// - Sides along lattice lines (0° and 60°) instead of the hex generator's offset rows: every
///   boundary particle is a corner or lies on a straight side of the convex hull, consecutive
///   boundary disks touch, and every interior disk next to a wall touches two consecutive wall
///   disks (Def. 4.2(ii)). Coordinates are `((2i + j) a, j h)` with `a` and `h ≈ a √3` rounded to
///   26 significant bits, so that every product is exact and the sides are exactly collinear for
///   the exact predicates.
/// - Only interior disks are jittered (uniformly in a disk of radius `jitter × 2a`, `jitter <=`
///   [`MAX_JITTER`]), which keeps the lattice triangulation Delaunay; the contact graph is that
///   triangulation, given as explicit edges.
/// - Four walls (`bottom`, `top`, `left`, `right`; the left and right ones without the corner
///   disks) translate outward along their normals by [`WALL_MOTION`] `× a`: the feasible set
///   contains `z = 0` (A1, second half), the gaps between walls stay below `min a` (A3), and with
///   `d` large against the wall motion the unconstrained minimizer shortens some edge (A1, first
///   half).
/// - δ is uniform in `[1/2, 1]` from `seed`: generic with probability one.
///
/// # Errors
/// [`Error::Field`] for `nx` or `ny` below 3, more than 5e7 disks, a radius or `d` that is not
/// finite and positive, or a jitter outside `[0, MAX_JITTER]`.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(8, 6, 0.5, 0.05, 7, 1e4)?;
/// let report = granet::check(&scene)?;
/// let h = report.hypotheses.expect("check reports hypotheses");
/// assert!(h.values().all(|c| c.holds == Some(true)));
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// `O(N)`.
pub fn regular_scene(
    nx: usize,
    ny: usize,
    radius: f64,
    jitter: f64,
    seed: u64,
    d: f64,
) -> Result<Scene> {
    let field = |name: &str, msg: String| Error::field(format!("regular_scene.{name}"), msg);
    if nx < 3 || ny < 3 {
        return Err(field(
            "nx",
            format!("nx and ny must be at least 3 for an interior (got {nx} × {ny})"),
        ));
    }
    if nx.checked_mul(ny).is_none_or(|n| n > 50_000_000) {
        return Err(field("nx", "nx * ny exceeds 5e7 particles".into()));
    }
    if !(radius.is_finite() && radius > 0.0) {
        return Err(field(
            "radius",
            format!("{radius} is not finite and positive"),
        ));
    }
    if !(d.is_finite() && d > 0.0) {
        return Err(field("d", format!("{d} is not finite and positive")));
    }
    if !(0.0..=MAX_JITTER).contains(&jitter) {
        return Err(field(
            "jitter",
            format!("{jitter} is outside [0, {MAX_JITTER}]"),
        ));
    }
    let a = round_bits(radius, 26);
    let h = round_bits(a * 3f64.sqrt(), 26);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let id = |i: usize, j: usize| j * nx + i;
    let mut particles = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let mut p = Point2::new((2 * i + j) as f64 * a, j as f64 * h);
            let interior = i > 0 && i + 1 < nx && j > 0 && j + 1 < ny;
            if interior && jitter > 0.0 {
                let rho = jitter * 2.0 * a * rng.random::<f64>().sqrt();
                let phi = std::f64::consts::TAU * rng.random::<f64>();
                p += nalgebra::Vector2::new(rho * phi.cos(), rho * phi.sin());
            }
            particles.push([p.x, p.y, a]);
        }
    }
    let mut edges = Vec::with_capacity(3 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            if i + 1 < nx {
                edges.push([id(i, j), id(i + 1, j)]);
            }
            if j + 1 < ny {
                edges.push([id(i, j), id(i, j + 1)]);
                if i > 0 {
                    edges.push([id(i, j), id(i - 1, j + 1)]);
                }
            }
        }
    }
    let e = WALL_MOTION * a;
    let (s, c) = (0.5, 3f64.sqrt() / 2.0);
    let group = |name: &str, ids: Vec<usize>, t: [f64; 2]| GroupSpec {
        name: Some(name.to_string()),
        particles: Some(ids),
        side: None,
        translate: t,
        rotate: 0.0,
        about: None,
    };
    let groups = vec![
        group("bottom", (0..nx).map(|i| id(i, 0)).collect(), [0.0, -e]),
        group("top", (0..nx).map(|i| id(i, ny - 1)).collect(), [0.0, e]),
        group(
            "left",
            (1..ny - 1).map(|j| id(0, j)).collect(),
            [-c * e, s * e],
        ),
        group(
            "right",
            (1..ny - 1).map(|j| id(nx - 1, j)).collect(),
            [c * e, -s * e],
        ),
    ];
    let mut scene = explicit_scene(particles, edges, groups, d, uniform_delta(seed));
    scene.name = Some(format!("regular {nx}x{ny}"));
    scene.outputs.hypotheses = true;
    scene.validate()?;
    Ok(scene)
}

/// `δ` uniform in `[1/2, 1]`, drawn from `seed`.
pub fn uniform_delta(seed: u64) -> Delta {
    Delta::Uniform {
        uniform: [0.5, 1.0],
        seed,
    }
}

/// A scene with every datum explicit: the particles, the edges (rule `explicit`), the groups,
/// `d` and `δ`; the default effects, solver settings and outputs. Not validated.
pub fn explicit_scene(
    particles: Vec<[f64; 3]>,
    edges: Vec<[usize; 2]>,
    groups: Vec<GroupSpec>,
    d: f64,
    delta: Delta,
) -> Scene {
    Scene {
        name: None,
        packing: PackingSpec {
            particles: Some(particles),
            generator: None,
        },
        contacts: ContactsSpec {
            rule: ContactRule::Explicit,
            edges: Some(edges),
            ..ContactsSpec::default()
        },
        groups,
        model: ModelSpec { d, delta },
        effects: Effects::default(),
        solve: SolveSettings::default(),
        outputs: Outputs::default(),
    }
}

/// `x` rounded to `bits` significant bits.
fn round_bits(x: f64, bits: i32) -> f64 {
    let e = x.abs().log2().floor() as i32;
    let scale = 2f64.powi(bits - 1 - e);
    (x * scale).round() / scale
}
