//! The scene file: what to build, which walls move, which effects and outputs to compute.
//!
//! A scene is read from TOML (or JSON, the same schema) and deserialized strictly: an unknown
//! key is an error that names it. [`Scene::validate`] then checks every value that serde cannot
//! (finite numbers, ranges, ids); the later stages check what needs the geometry (duplicate
//! centres, crossing edges, interpenetrating walls).

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};

use crate::error::{finite, Error, Result};

/// A whole scene, as in the scene file (see `docs/reference.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// A name for reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The particles, given or generated.
    pub packing: PackingSpec,
    /// How the contact graph is made.
    #[serde(default)]
    pub contacts: ContactsSpec,
    /// Boundary groups and their rigid motions; particles in no group are interior.
    #[serde(default, deserialize_with = "groups_of_ids")]
    pub groups: Vec<GroupSpec>,
    /// Spring constants and pre-stress.
    #[serde(default)]
    pub model: ModelSpec,
    /// The physics the scene calls for.
    #[serde(default)]
    pub effects: Effects,
    /// Solver settings.
    #[serde(default)]
    pub solve: SolveSettings,
    /// What to compute and report; nothing else is computed.
    #[serde(default)]
    pub outputs: Outputs,
}

/// `[packing]`: exactly one of `particles` or `generator`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackingSpec {
    /// `[x, y, radius]` per particle; the input order gives the ids.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub particles: Option<Vec<[f64; 3]>>,
    /// A generated packing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generator: Option<Generator>,
}

/// Packing generators.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Generator {
    /// A hexagonal (triangular-lattice) packing of `ny` rows of `nx` disks, odd rows shifted by
    /// half a spacing, spacing `2 radius`, centres jittered uniformly in a disk of radius
    /// `jitter * spacing`, radii drawn uniformly in `radius * [1 - p, 1 + p]` with
    /// `p = polydispersity`.
    Hex {
        /// Disks per row (>= 2).
        nx: usize,
        /// Rows (>= 2).
        ny: usize,
        /// Mean radius.
        radius: f64,
        /// Centre jitter as a fraction of the spacing, in `[0, 0.5)`.
        #[serde(default)]
        jitter: f64,
        /// Seed of the jitter and radii.
        #[serde(default)]
        seed: u64,
        /// Relative spread of the radii, in `[0, 1)`.
        #[serde(default)]
        polydispersity: f64,
    },
}

/// The contact rule.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ContactRule {
    /// The Delaunay graph of the centres (exact predicates).
    #[default]
    Delaunay,
    /// Pairs with `|x_i - x_j| <= (a_i + a_j)(1 + tolerance)`.
    Touching,
    /// The edges listed in `edges`.
    Explicit,
}

/// `[contacts]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactsSpec {
    /// The rule.
    #[serde(default)]
    pub rule: ContactRule,
    /// Relative gap tolerance of the `touching` rule.
    #[serde(default = "default_touch_tolerance")]
    pub tolerance: f64,
    /// The edges of the `explicit` rule.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edges: Option<Vec<[usize; 2]>>,
}

fn default_touch_tolerance() -> f64 {
    1e-6
}

impl Default for ContactsSpec {
    fn default() -> Self {
        Self {
            rule: ContactRule::Delaunay,
            tolerance: default_touch_tolerance(),
            edges: None,
        }
    }
}

/// A side of a generated rectangular packing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// The first row.
    Bottom,
    /// The last row.
    Top,
    /// The first disk of every row but the first and the last.
    Left,
    /// The last disk of every row but the first and the last.
    Right,
}

/// `[[groups]]`: one boundary group and its rigid motion `u = c + alpha K (x - about)`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupSpec {
    /// A name for messages and reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Member ids.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub particles: Option<Vec<usize>>,
    /// Members by side (generated packings only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub side: Option<Side>,
    /// The translation `c`.
    #[serde(default)]
    pub translate: [f64; 2],
    /// The infinitesimal rotation `alpha` (clockwise positive).
    #[serde(default)]
    pub rotate: f64,
    /// The centre of rotation `x*`; the group's centroid when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub about: Option<[f64; 2]>,
}

/// `[[groups]]` as read: the ids as signed integers, so that a negative one is named with its
/// group instead of serde's "expected usize".
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GroupData {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    particles: Option<Vec<i64>>,
    #[serde(default)]
    side: Option<Side>,
    #[serde(default)]
    translate: [f64; 2],
    #[serde(default)]
    rotate: f64,
    #[serde(default)]
    about: Option<[f64; 2]>,
}

fn groups_of_ids<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> std::result::Result<Vec<GroupSpec>, D::Error> {
    let groups = Vec::<GroupData>::deserialize(deserializer)?;
    let mut out = Vec::with_capacity(groups.len());
    for (k, g) in groups.into_iter().enumerate() {
        let mut spec = GroupSpec {
            name: g.name,
            particles: None,
            side: g.side,
            translate: g.translate,
            rotate: g.rotate,
            about: g.about,
        };
        if let Some(ids) = g.particles {
            let ids = ids.into_iter().map(|id| {
                usize::try_from(id).map_err(|_| {
                    de::Error::custom(format!(
                        "groups[{k}].particles ({}): particle id {id} is negative (ids count \
                         the particles from 0)",
                        spec.label(k)
                    ))
                })
            });
            spec.particles = Some(ids.collect::<std::result::Result<_, _>>()?);
        }
        out.push(spec);
    }
    Ok(out)
}

impl GroupSpec {
    /// The name used in messages: the given name, or `groups[k]`.
    pub fn label(&self, index: usize) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("groups[{index}]"))
    }
}

/// `[model]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// The pre-stress scale `d > 0`.
    #[serde(default = "default_d")]
    pub d: f64,
    /// The relative pre-stress `delta_e` in `[1/2, 1]`.
    #[serde(default)]
    pub delta: Delta,
}

fn default_d() -> f64 {
    1e4
}

impl Default for ModelSpec {
    fn default() -> Self {
        Self {
            d: default_d(),
            delta: Delta::default(),
        }
    }
}

/// How `delta_e` is given.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Delta {
    /// The same value on every edge.
    Constant(f64),
    /// One value per edge in canonical edge order.
    List(Vec<f64>),
    /// Independent uniform draws in `[lo, hi]` from `seed`, in canonical edge order.
    Uniform {
        /// `[lo, hi]`.
        uniform: [f64; 2],
        /// The seed.
        seed: u64,
    },
}

impl Default for Delta {
    fn default() -> Self {
        Delta::Uniform {
            uniform: [0.5, 1.0],
            seed: 0,
        }
    }
}

impl<'de> Deserialize<'de> for Delta {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct DeltaVisitor;
        impl<'de> Visitor<'de> for DeltaVisitor {
            type Value = Delta;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number, a list of numbers in canonical edge order, or { uniform = [lo, hi], seed = S }")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Delta, E> {
                Ok(Delta::Constant(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Delta, E> {
                Ok(Delta::Constant(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Delta, E> {
                Ok(Delta::Constant(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Delta, A::Error> {
                let mut values = Vec::with_capacity(seq.size_hint().unwrap_or(0));
                while let Some(v) = seq.next_element::<f64>()? {
                    values.push(v);
                }
                Ok(Delta::List(values))
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                mut map: A,
            ) -> std::result::Result<Delta, A::Error> {
                let mut uniform = None;
                let mut seed = None;
                while let Some(key) = map.next_key::<String>()? {
                    match key.as_str() {
                        "uniform" => uniform = Some(map.next_value::<[f64; 2]>()?),
                        "seed" => seed = Some(map.next_value::<u64>()?),
                        other => return Err(de::Error::unknown_field(other, &["uniform", "seed"])),
                    }
                }
                let uniform = uniform.ok_or_else(|| de::Error::missing_field("uniform"))?;
                Ok(Delta::Uniform {
                    uniform,
                    seed: seed.unwrap_or(0),
                })
            }
        }
        deserializer.deserialize_any(DeltaVisitor)
    }
}

/// `[effects]`: the physics the scene calls for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Effects {
    /// Enforce `t_e >= 0`; without it the problem is one sparse least-squares solve.
    #[serde(default = "yes")]
    pub impenetrability: bool,
    /// Pre-stress `d_e = d delta_e`; without it `d_e = 0`.
    #[serde(default = "yes")]
    pub prestress: bool,
    /// Apply the wall motion in this many equal increments, each solve started from the last
    /// (the linearized model is path-independent: the final answer is the one-step answer; the
    /// steps show how the contact network evolves and what warm starts save). In `[1, 10000]`.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub steps: usize,
    /// Where the steps are solved: at the reference geometry (`fixed`) or each at the
    /// geometry the previous steps left (`updated`, a quasi-static load path, docs/load-path.md).
    #[serde(default, skip_serializing_if = "Geometry::is_fixed")]
    pub geometry: Geometry,
    /// The pre-stress `δ` a contact made along an updated load path carries.
    #[serde(default, skip_serializing_if = "NewContactPrestress::is_default")]
    pub new_contact_prestress: NewContactPrestress,
}

/// `[effects] geometry`: the geometry each load step is linearized at.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Geometry {
    /// Every step at the reference configuration: the linear model of the paper.
    #[default]
    Fixed,
    /// Each step at the configuration the previous steps left, the contacts found again.
    Updated,
}

impl Geometry {
    fn is_fixed(&self) -> bool {
        *self == Geometry::Fixed
    }
}

/// `[effects] new_contact_prestress`: a number `δ` in `[0, 1]`, or `"mean"` for the mean `δ` of
/// the reference contacts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum NewContactPrestress {
    /// This `δ` (`d_e = d δ`).
    Value(f64),
    /// A named rule.
    Named(PrestressRule),
}

/// The named rules of [`NewContactPrestress`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PrestressRule {
    /// The mean `δ` of the reference contacts.
    Mean,
}

impl Default for NewContactPrestress {
    fn default() -> Self {
        NewContactPrestress::Named(PrestressRule::Mean)
    }
}

impl NewContactPrestress {
    fn is_default(&self) -> bool {
        *self == NewContactPrestress::default()
    }

    /// The `δ` of a new contact, given the reference contacts' `δ`.
    pub fn delta(&self, reference: &[f64]) -> f64 {
        match self {
            NewContactPrestress::Value(v) => *v,
            NewContactPrestress::Named(PrestressRule::Mean) if reference.is_empty() => 0.75,
            NewContactPrestress::Named(PrestressRule::Mean) => {
                reference.iter().sum::<f64>() / reference.len() as f64
            }
        }
    }
}

fn one() -> usize {
    1
}

fn is_one(v: &usize) -> bool {
    *v == 1
}

fn yes() -> bool {
    true
}

impl Default for Effects {
    fn default() -> Self {
        Self {
            impenetrability: true,
            prestress: true,
            steps: 1,
            geometry: Geometry::Fixed,
            new_contact_prestress: NewContactPrestress::default(),
        }
    }
}

/// Which equivalent form of the QP is handed to clarabel.
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum QpForm {
    /// Variables `z` only: `P = R^T R / d`, `E` inequality rows.
    Reduced,
    /// Variables `(z, theta)`: `theta - R z = a` and `theta >= 0`; `P` diagonal.
    #[default]
    Lifted,
}

impl QpForm {
    /// The scene file's word.
    pub fn word(self) -> &'static str {
        match self {
            QpForm::Reduced => "reduced",
            QpForm::Lifted => "lifted",
        }
    }
}

/// A parser's message on one line, each of its lines cut to 160 characters: the TOML parser
/// quotes the offending source line, which for a scene with every particle inline is the
/// whole packing.
fn one_line(message: &str) -> String {
    message
        .trim_end()
        .lines()
        .map(|l| {
            if l.chars().count() > 160 {
                format!("{}…", l.chars().take(160).collect::<String>())
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Which interior-point solver answers a non-exact solve.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// granet's interior point first and, when it does not converge (a stall, an empty
    /// constraint set, the iteration cap), clarabel on the same problem, whose answer (or
    /// certificate of infeasibility) is then reported (the default).
    #[default]
    Auto,
    /// clarabel-rs on the lifted or reduced form.
    Clarabel,
    /// granet's own primal-dual interior point on the normal equations `Rᵀ W R`
    /// ([`crate::unstable::solver::ipm`]): one `2n × 2n` Cholesky per iteration with the symbolic part
    /// done once.
    Ipm,
}

/// `[solve]`: solver settings, with [`Default`] and [`SolveSettings::validate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "SolveSpec")]
pub struct SolveSettings {
    /// The gap and feasibility tolerances (relative) of the interior point alone, in
    /// `[1e-14, 1e-1]`; the certified route runs its interior point at least this far.
    pub tolerance: f64,
    /// Certify the answer (the default): every contact solid or broken, with the backward
    /// error `ε` of [`crate::unstable::solver::certify`]; `false` for the interior point alone. When the
    /// file names a `solver` and not this, it is `false`.
    pub exact: bool,
    /// The form of the QP handed to clarabel.
    pub form: QpForm,
    /// The interior point's iteration cap (and clarabel's). With `solver = "auto"` an interior
    /// point that reaches it still making progress goes on for up to as many more before
    /// clarabel is tried.
    pub max_iter: u32,
    /// The interior point of a solve with `exact = false`.
    pub solver: Solver,
    /// Seconds the solve may take (0: no limit); past it the solve ends with the status
    /// `time_limit` and the best answer so far, uncertified.
    pub time_limit: f64,
}

/// `[solve]` as a scene file gives it: a `solver` named without `exact` asks for that interior
/// point alone.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SolveSpec {
    #[serde(default = "default_tolerance")]
    tolerance: f64,
    #[serde(default)]
    exact: Option<bool>,
    #[serde(default)]
    form: QpForm,
    #[serde(default = "default_max_iter")]
    max_iter: u32,
    #[serde(default)]
    solver: Option<Solver>,
    #[serde(default)]
    time_limit: f64,
}

impl From<SolveSpec> for SolveSettings {
    fn from(spec: SolveSpec) -> Self {
        let mut settings = SolveSettings {
            tolerance: spec.tolerance,
            form: spec.form,
            max_iter: spec.max_iter,
            time_limit: spec.time_limit,
            ..SolveSettings::default()
        };
        settings.choose(spec.exact, spec.solver);
        settings
    }
}

impl SolveSettings {
    /// Applies a choice of `exact` and `solver` (each when given): a solver named without
    /// `exact` asks for that solver alone, uncertified.
    pub fn choose(&mut self, exact: Option<bool>, solver: Option<Solver>) {
        if let Some(solver) = solver {
            self.solver = solver;
        }
        self.exact = exact.unwrap_or(self.exact && solver.is_none());
    }
}

fn default_tolerance() -> f64 {
    1e-8
}

fn default_exact() -> bool {
    true
}

fn default_max_iter() -> u32 {
    200
}

impl Default for SolveSettings {
    fn default() -> Self {
        Self {
            tolerance: default_tolerance(),
            exact: default_exact(),
            form: QpForm::default(),
            max_iter: default_max_iter(),
            solver: Solver::default(),
            time_limit: 0.0,
        }
    }
}

impl SolveSettings {
    /// Checks ranges.
    pub fn validate(&self) -> Result<()> {
        let t = finite(|| "solve.tolerance".into(), self.tolerance)?;
        if !(1e-14..=1e-1).contains(&t) {
            return Err(Error::field(
                "solve.tolerance",
                format!("{t} is outside [1e-14, 0.1]"),
            ));
        }
        let limit = finite(|| "solve.time_limit".into(), self.time_limit)?;
        if limit < 0.0 {
            return Err(Error::field(
                "solve.time_limit",
                "must be at least 0 (seconds; 0: no limit)",
            ));
        }
        if self.max_iter == 0 {
            return Err(Error::field("solve.max_iter", "must be at least 1"));
        }
        Ok(())
    }
}

/// `[outputs]`: what to compute.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outputs {
    /// Per-contact elongation, reaction and state.
    #[serde(default = "yes")]
    pub contacts: bool,
    /// The Theorem 5.1 check per interior vertex.
    #[serde(default = "yes")]
    pub theorem: bool,
    /// The hypotheses report.
    #[serde(default)]
    pub hypotheses: bool,
    /// Hop radii `k` of the order parameter.
    #[serde(default)]
    pub order_parameter: Vec<usize>,
    /// An `.svg` path to draw the network into (empty: none).
    #[serde(default)]
    pub plot: String,
    /// The rigid clusters of the solid network ([`crate::analysis::clusters`]).
    #[serde(default)]
    pub rigid_clusters: bool,
    /// Two group names: whether one rigid cluster joins them (implies `rigid_clusters`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub percolates: Option<[String; 2]>,
    /// Steps of an updated load path (1-based) whose centres, contacts and states are kept,
    /// for pictures along the path (in the outcome, not the result JSON).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub path_frames: Vec<usize>,
}

impl Default for Outputs {
    fn default() -> Self {
        Self {
            contacts: true,
            theorem: true,
            hypotheses: false,
            order_parameter: Vec::new(),
            plot: String::new(),
            rigid_clusters: false,
            percolates: None,
            path_frames: Vec::new(),
        }
    }
}

/// The embedded default scene: a dilatant shear box.
pub const DEFAULT_SCENE: &str = include_str!("default_scene.toml");

/// A hex packing in a dilatant shear box: the one builder behind the default scene,
/// [`Scene::shear_box`], Python's `Scene.hex` and the hex strategies.
///
/// Rows of `nx` disks (odd rows shifted by half a spacing `2 radius`), centres jittered by
/// `jitter` spacings and radii spread by `polydispersity`, both from `seed`. The first row is the
/// fixed group `bottom`, the last row the group `top` translated by `(shear, lift)`, and the end
/// disks of the other rows the groups `left` and `right`, translated by half of that.
#[derive(Debug, Clone, PartialEq)]
pub struct ShearBox {
    /// Disks per row.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// Mean radius.
    pub radius: f64,
    /// Centre jitter as a fraction of the spacing.
    pub jitter: f64,
    /// Seed of the jitter and the radii.
    pub seed: u64,
    /// Relative spread of the radii.
    pub polydispersity: f64,
    /// The top wall's horizontal translation.
    pub shear: f64,
    /// The top wall's vertical translation.
    pub lift: f64,
}

impl Default for ShearBox {
    /// The default scene's box: 16 × 16 disks of radius 0.5, jitter 0.05, shear = lift = 0.05.
    fn default() -> Self {
        ShearBox {
            nx: 16,
            ny: 16,
            radius: 0.5,
            jitter: 0.05,
            seed: 0,
            polydispersity: 0.0,
            shear: 0.05,
            lift: 0.05,
        }
    }
}

impl ShearBox {
    /// The `[packing]` section: the hex generator.
    pub fn packing(&self) -> PackingSpec {
        PackingSpec {
            particles: None,
            generator: Some(Generator::Hex {
                nx: self.nx,
                ny: self.ny,
                radius: self.radius,
                jitter: self.jitter,
                seed: self.seed,
                polydispersity: self.polydispersity,
            }),
        }
    }

    /// The four walls `bottom`, `top`, `left` and `right`.
    pub fn groups(&self) -> Vec<GroupSpec> {
        let half = [0.5 * self.shear, 0.5 * self.lift];
        [
            ("bottom", Side::Bottom, [0.0, 0.0]),
            ("top", Side::Top, [self.shear, self.lift]),
            ("left", Side::Left, half),
            ("right", Side::Right, half),
        ]
        .into_iter()
        .map(|(name, side, translate)| GroupSpec {
            name: Some(name.to_string()),
            side: Some(side),
            translate,
            ..GroupSpec::default()
        })
        .collect()
    }
}

impl Scene {
    /// Parses TOML text and validates it.
    ///
    /// # Examples
    /// ```
    /// let scene = granet::Scene::from_toml_str(granet::scene::DEFAULT_SCENE)?;
    /// assert_eq!(scene.groups.len(), 4);
    /// # Ok::<(), granet::Error>(())
    /// ```
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let scene: Scene = toml::from_str(text).map_err(|e| Error::Parse {
            format: "TOML",
            message: one_line(&e.to_string()),
        })?;
        scene.validate()?;
        Ok(scene)
    }

    /// Parses JSON text (the same schema) and validates it.
    pub fn from_json_str(text: &str) -> Result<Self> {
        let scene: Scene = serde_json::from_str(text).map_err(|e| Error::Parse {
            format: "JSON",
            message: one_line(&e.to_string()),
        })?;
        scene.validate()?;
        Ok(scene)
    }

    /// Reads a scene file: JSON when the name ends in `.json`, TOML otherwise.
    pub fn from_file(path: impl AsRef<std::path::Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let is_json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        if is_json {
            Self::from_json_str(&text)
        } else {
            Self::from_toml_str(&text)
        }
    }

    /// The embedded default scene.
    pub fn default_scene() -> Self {
        Self::from_toml_str(DEFAULT_SCENE).expect("the embedded default scene is valid")
    }

    /// The embedded default scene (a dilatant shear box) with a `side × side` hex packing of
    /// radius 0.5 and the given seed, jitter and polydispersity: the boxes of
    /// `granet bench` and `granet stress`.
    ///
    /// # Examples
    /// ```
    /// let scene = granet::Scene::shear_box(24, 1, 0.05, 0.2);
    /// assert_eq!(granet::Built::new(&scene)?.packing.len(), 24 * 24);
    /// # Ok::<(), granet::Error>(())
    /// ```
    pub fn shear_box(side: usize, seed: u64, jitter: f64, polydispersity: f64) -> Self {
        let shear_box = ShearBox {
            nx: side,
            ny: side,
            seed,
            jitter,
            polydispersity,
            ..ShearBox::default()
        };
        Scene {
            packing: shear_box.packing(),
            groups: shear_box.groups(),
            ..Self::default_scene()
        }
    }

    /// Serializes the scene as TOML (the file format `from_toml_str` reads).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("scenes serialize")
    }

    /// Checks every value that does not need the geometry: finite numbers, ranges, the shape of
    /// each section. Ids are checked against the packing when it is built.
    pub fn validate(&self) -> Result<()> {
        validate_effects(&self.effects)?;
        validate_packing(&self.packing)?;
        validate_contacts(&self.contacts)?;
        let generated = self.packing.generator.is_some();
        for (k, group) in self.groups.iter().enumerate() {
            validate_group(k, group, generated)?;
        }
        validate_model(&self.model)?;
        self.solve.validate()?;
        validate_outputs(&self.outputs, &self.groups)?;
        validate_path_frames(&self.outputs.path_frames, &self.effects)
    }
}

/// `[effects]`: the number of load steps is in `[1, 10000]`; an updated geometry needs
/// impenetrability; a new contact's pre-stress is in `[0, 1]`.
fn validate_effects(effects: &Effects) -> Result<()> {
    if !(1..=10_000).contains(&effects.steps) {
        return Err(Error::field(
            "effects.steps",
            format!("{} is outside [1, 10000]", effects.steps),
        ));
    }
    if effects.geometry == Geometry::Updated && !effects.impenetrability {
        return Err(Error::field(
            "effects.geometry",
            "\"updated\" needs impenetrability = true: without the constraint there are no \
             contacts to find again",
        ));
    }
    if let NewContactPrestress::Value(v) = effects.new_contact_prestress {
        if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
            return Err(Error::field(
                "effects.new_contact_prestress",
                format!("{v} is outside [0, 1] (or give \"mean\")"),
            ));
        }
    }
    Ok(())
}

/// `[packing]`: exactly one of a particle list or a generator, and that one valid.
fn validate_packing(packing: &PackingSpec) -> Result<()> {
    match (&packing.particles, &packing.generator) {
        (Some(_), Some(_)) => Err(Error::field(
            "packing",
            "give exactly one of `particles` or `generator`, not both",
        )),
        (None, None) => Err(Error::field(
            "packing",
            "give exactly one of `particles` or `generator`",
        )),
        (Some(list), None) => validate_particles(list),
        (None, Some(generator)) => validate_generator(generator),
    }
}

/// `packing.particles`: a non-empty list of finite centres and positive finite radii.
fn validate_particles(list: &[[f64; 3]]) -> Result<()> {
    if list.is_empty() {
        return Err(Error::field("packing.particles", "the list is empty"));
    }
    for (i, p) in list.iter().enumerate() {
        for (k, name) in ["x", "y", "radius"].iter().enumerate() {
            finite(|| format!("packing.particles[{i}] ({name})"), p[k])?;
        }
        if p[2] <= 0.0 {
            return Err(Error::NonPositiveRadius {
                particle: i,
                radius: p[2],
            });
        }
    }
    Ok(())
}

/// `packing.generator`: at least 2 × 2 disks and at most 5e7, a positive radius, and jitter and
/// polydispersity in their ranges.
fn validate_generator(generator: &Generator) -> Result<()> {
    let Generator::Hex {
        nx,
        ny,
        radius,
        jitter,
        polydispersity,
        ..
    } = generator;
    if *nx < 2 || *ny < 2 {
        return Err(Error::field(
            "packing.generator",
            format!("nx and ny must be at least 2 (got nx = {nx}, ny = {ny})"),
        ));
    }
    nx.checked_mul(*ny)
        .filter(|n| *n <= 50_000_000)
        .ok_or_else(|| Error::field("packing.generator", "nx * ny exceeds 5e7 particles"))?;
    let r = finite(|| "packing.generator.radius".into(), *radius)?;
    if r <= 0.0 {
        return Err(Error::field(
            "packing.generator.radius",
            format!("{r} is not positive"),
        ));
    }
    let j = finite(|| "packing.generator.jitter".into(), *jitter)?;
    if !(0.0..0.5).contains(&j) {
        return Err(Error::field(
            "packing.generator.jitter",
            format!("{j} is outside [0, 0.5)"),
        ));
    }
    let p = finite(
        || "packing.generator.polydispersity".into(),
        *polydispersity,
    )?;
    if !(0.0..1.0).contains(&p) {
        return Err(Error::field(
            "packing.generator.polydispersity",
            format!("{p} is outside [0, 1)"),
        ));
    }
    Ok(())
}

/// `[contacts]`: a non-negative tolerance, and an edge list exactly when the rule is
/// `explicit`.
fn validate_contacts(contacts: &ContactsSpec) -> Result<()> {
    let t = finite(|| "contacts.tolerance".into(), contacts.tolerance)?;
    if t < 0.0 {
        return Err(Error::field(
            "contacts.tolerance",
            format!("{t} is negative"),
        ));
    }
    match (contacts.rule, &contacts.edges) {
        (ContactRule::Explicit, None) => Err(Error::field(
            "contacts.edges",
            "rule = \"explicit\" needs an edge list",
        )),
        (ContactRule::Delaunay | ContactRule::Touching, Some(_)) => Err(Error::field(
            "contacts.edges",
            "an edge list is only read with rule = \"explicit\"",
        )),
        _ => Ok(()),
    }
}

/// `groups[k]`: members given one way (a `side` only for a `generated` packing) and a finite
/// motion.
fn validate_group(k: usize, g: &GroupSpec, generated: bool) -> Result<()> {
    let label = g.label(k);
    match (&g.particles, &g.side) {
        (Some(_), Some(_)) | (None, None) => {
            return Err(Error::field(
                format!("groups[{k}] ({label})"),
                "give exactly one of `particles` or `side`",
            ))
        }
        (None, Some(_)) if !generated => {
            return Err(Error::field(
                format!("groups[{k}].side ({label})"),
                "`side` selects particles of a generated packing; list `particles` instead",
            ))
        }
        _ => {}
    }
    finite(
        || format!("groups[{k}].translate ({label})"),
        g.translate[0],
    )?;
    finite(
        || format!("groups[{k}].translate ({label})"),
        g.translate[1],
    )?;
    finite(|| format!("groups[{k}].rotate ({label})"), g.rotate)?;
    if let Some(about) = g.about {
        finite(|| format!("groups[{k}].about ({label})"), about[0])?;
        finite(|| format!("groups[{k}].about ({label})"), about[1])?;
    }
    Ok(())
}

/// `[model]`: a positive pre-stress scale `d` and every `delta_e` in `[1/2, 1]`.
fn validate_model(model: &ModelSpec) -> Result<()> {
    let d = finite(|| "model.d".into(), model.d)?;
    if d <= 0.0 {
        return Err(Error::field("model.d", format!("{d} is not positive")));
    }
    match &model.delta {
        Delta::Constant(v) => validate_delta("model.delta".into(), *v),
        Delta::List(list) => list.iter().enumerate().try_for_each(|(e, v)| {
            validate_delta(
                format!("model.delta[{e}] (edge {e} in canonical order)"),
                *v,
            )
        }),
        Delta::Uniform { uniform, .. } => {
            validate_delta("model.delta.uniform[0]".into(), uniform[0])?;
            validate_delta("model.delta.uniform[1]".into(), uniform[1])?;
            if uniform[0] > uniform[1] {
                return Err(Error::field(
                    "model.delta.uniform",
                    format!("lo = {} exceeds hi = {}", uniform[0], uniform[1]),
                ));
            }
            Ok(())
        }
    }
}

/// One relative pre-stress `delta_e`, named `field` in the message: finite and in `[1/2, 1]`.
fn validate_delta(field: String, v: f64) -> Result<()> {
    finite(|| field.clone(), v)?;
    if !(0.5..=1.0).contains(&v) {
        return Err(Error::field(field, format!("{v} is outside [1/2, 1]")));
    }
    Ok(())
}

/// `[outputs]`: an SVG plot path, and a percolation pair of two different group names.
fn validate_outputs(outputs: &Outputs, groups: &[GroupSpec]) -> Result<()> {
    if !outputs.plot.is_empty() && !outputs.plot.ends_with(".svg") {
        return Err(Error::field(
            "outputs.plot",
            format!(
                "{:?}: the command line draws SVG (use a .svg path; PNG comes from the Python package)",
                outputs.plot
            ),
        ));
    }
    match &outputs.percolates {
        Some(pair) => validate_percolates(pair, groups),
        None => Ok(()),
    }
}

/// `outputs.path_frames`: steps of an updated load path, each in `[1, steps]`, none twice.
fn validate_path_frames(frames: &[usize], effects: &Effects) -> Result<()> {
    if frames.is_empty() {
        return Ok(());
    }
    if effects.geometry != Geometry::Updated {
        return Err(Error::field(
            "outputs.path_frames",
            "keeps steps of a load path: it needs [effects] geometry = \"updated\"",
        ));
    }
    let mut seen = std::collections::BTreeSet::new();
    for &k in frames {
        if !(1..=effects.steps).contains(&k) {
            return Err(Error::field(
                "outputs.path_frames",
                format!("step {k} is outside [1, {}] (effects.steps)", effects.steps),
            ));
        }
        if !seen.insert(k) {
            return Err(Error::field(
                "outputs.path_frames",
                format!("step {k} is given twice"),
            ));
        }
    }
    Ok(())
}

/// `outputs.percolates`: both names are groups' labels, and they differ.
fn validate_percolates(pair: &[String; 2], groups: &[GroupSpec]) -> Result<()> {
    let names: Vec<String> = groups.iter().enumerate().map(|(k, g)| g.label(k)).collect();
    for (k, name) in pair.iter().enumerate() {
        if !names.contains(name) {
            return Err(Error::field(
                format!("outputs.percolates[{k}]"),
                format!("{name:?} is not a group (the groups are {names:?})"),
            ));
        }
    }
    if pair[0] == pair[1] {
        return Err(Error::field(
            "outputs.percolates",
            format!("names the same group twice ({:?})", pair[0]),
        ));
    }
    Ok(())
}
