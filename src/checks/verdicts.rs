//! What the checks give: a [`Check`] per hypothesis, gathered in [`Hypotheses`], one field per
//! [`Hypothesis`].

use serde::{Deserialize, Deserializer, Serialize};

use super::witness::{self, Witness};

/// One hypothesis check: a verdict with its evidence.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Check {
    /// `true`, `false`, or `null` (undecided, with the reason in `detail`).
    pub holds: Option<bool>,
    /// For `true`: a certificate where one exists; for `false`: the vertices or edges that
    /// break it (one type per hypothesis, in [`witness`]). Absent from the JSON when there is
    /// none (`default` tells the schema so).
    #[serde(skip_serializing_if = "Witness::is_none", default)]
    pub witness: Witness,
    /// What was decided and how.
    pub detail: String,
}

/// A [`Check`] as the JSON holds it, its witness read as the type `W` of its hypothesis (the
/// JSON alone does not say which hypothesis a witness belongs to).
#[derive(Deserialize)]
struct CheckOf<W> {
    holds: Option<bool>,
    #[serde(default = "Option::default")]
    witness: Option<W>,
    detail: String,
}

impl<W: Into<Witness>> From<CheckOf<W>> for Check {
    fn from(c: CheckOf<W>) -> Check {
        Check {
            holds: c.holds,
            witness: c.witness.map_or(Witness::None, Into::into),
            detail: c.detail,
        }
    }
}

/// Reads a [`Check`] whose witness has the type `W`.
fn typed<'de, W, D>(d: D) -> Result<Check, D::Error>
where
    W: Deserialize<'de> + Into<Witness>,
    D: Deserializer<'de>,
{
    CheckOf::<W>::deserialize(d).map(Check::from)
}

/// [`typed`] for a check that may be absent.
fn typed_opt<'de, W, D>(d: D) -> Result<Option<Check>, D::Error>
where
    W: Deserialize<'de> + Into<Witness>,
    D: Deserializer<'de>,
{
    Option::<CheckOf<W>>::deserialize(d).map(|c| c.map(Check::from))
}

/// The name of a hypothesis of the paper, or of the standing assumption checked after a solve.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Hypothesis {
    /// Γ triangulates a convex polygon with the boundary on its outer face.
    Triangulation,
    /// Γ is the Delaunay graph of the centres.
    Delaunay,
    /// Def. 4.2(i): the triangles can be ordered so that each shares an edge with an earlier one.
    SequentialTriangles,
    /// Def. 4.2(ii): every boundary edge is adjacent to the interior as the paper asks.
    BoundaryAdjacency,
    /// Def. 4.1: the cells are connected.
    CellConnected,
    /// Prop. 4.3: the greedy Γ_max anchors every interior particle.
    Anchored,
    /// rank R = 2n (Prop. 4.4: the displacements are unique).
    FullRank,
    /// A1, first half: without impenetrability the pre-stress alone is not in equilibrium.
    A1UnconstrainedInfeasible,
    /// A1, second half: the constraint set is not empty.
    A1Feasible,
    /// A3: the gaps between non-neighbours.
    A3Gaps,
    /// Eq. (5.16): the pre-stress is generic.
    GenericPrestress,
    /// After a solve: no two disks that are not in contact come to overlap.
    NoNewContacts,
}

impl Hypothesis {
    /// The paper's hypotheses in the order the checks run (the standing assumption after a
    /// solve is not among them).
    pub const PAPER: [Hypothesis; 11] = [
        Hypothesis::Triangulation,
        Hypothesis::Delaunay,
        Hypothesis::SequentialTriangles,
        Hypothesis::BoundaryAdjacency,
        Hypothesis::CellConnected,
        Hypothesis::Anchored,
        Hypothesis::FullRank,
        Hypothesis::A1UnconstrainedInfeasible,
        Hypothesis::A1Feasible,
        Hypothesis::A3Gaps,
        Hypothesis::GenericPrestress,
    ];

    /// Every name, the standing assumption last.
    pub const ALL: [Hypothesis; 12] = {
        let mut all = [Hypothesis::NoNewContacts; 12];
        let mut k = 0;
        while k < Hypothesis::PAPER.len() {
            all[k] = Hypothesis::PAPER[k];
            k += 1;
        }
        all
    };

    /// The name in the result JSON.
    pub const fn word(self) -> &'static str {
        match self {
            Hypothesis::Triangulation => "triangulation",
            Hypothesis::Delaunay => "delaunay",
            Hypothesis::SequentialTriangles => "sequential_triangles",
            Hypothesis::BoundaryAdjacency => "boundary_adjacency",
            Hypothesis::CellConnected => "cell_connected",
            Hypothesis::Anchored => "anchored",
            Hypothesis::FullRank => "full_rank",
            Hypothesis::A1UnconstrainedInfeasible => "a1_unconstrained_infeasible",
            Hypothesis::A1Feasible => "a1_feasible",
            Hypothesis::A3Gaps => "a3_gaps",
            Hypothesis::GenericPrestress => "generic_prestress",
            Hypothesis::NoNewContacts => "no_new_contacts",
        }
    }

    /// The hypothesis named `word`, if any.
    pub fn from_word(word: &str) -> Option<Hypothesis> {
        Hypothesis::ALL.into_iter().find(|h| h.word() == word)
    }
}

impl std::fmt::Display for Hypothesis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.word())
    }
}

/// Every name in the alphabetical order of its word, the order of the JSON keys.
const BY_NAME: [Hypothesis; 12] = [
    Hypothesis::A1Feasible,
    Hypothesis::A1UnconstrainedInfeasible,
    Hypothesis::A3Gaps,
    Hypothesis::Anchored,
    Hypothesis::BoundaryAdjacency,
    Hypothesis::CellConnected,
    Hypothesis::Delaunay,
    Hypothesis::FullRank,
    Hypothesis::GenericPrestress,
    Hypothesis::NoNewContacts,
    Hypothesis::SequentialTriangles,
    Hypothesis::Triangulation,
];

/// Every hypothesis check of a scene, one field each. The fields are in the alphabetical
/// order of their names, the order of the result JSON and of [`Hypotheses::iter`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Hypotheses {
    /// [`Hypothesis::A1Feasible`].
    #[serde(deserialize_with = "typed::<witness::A1Feasible, _>")]
    pub a1_feasible: Check,
    /// [`Hypothesis::A1UnconstrainedInfeasible`].
    #[serde(deserialize_with = "typed::<witness::A1Unconstrained, _>")]
    pub a1_unconstrained_infeasible: Check,
    /// [`Hypothesis::A3Gaps`].
    #[serde(deserialize_with = "typed::<witness::A3Gaps, _>")]
    pub a3_gaps: Check,
    /// [`Hypothesis::Anchored`].
    #[serde(deserialize_with = "typed::<witness::Anchored, _>")]
    pub anchored: Check,
    /// [`Hypothesis::BoundaryAdjacency`].
    #[serde(deserialize_with = "typed::<witness::BoundaryAdjacency, _>")]
    pub boundary_adjacency: Check,
    /// [`Hypothesis::CellConnected`].
    #[serde(deserialize_with = "typed::<witness::CellConnected, _>")]
    pub cell_connected: Check,
    /// [`Hypothesis::Delaunay`].
    #[serde(deserialize_with = "typed::<witness::Delaunay, _>")]
    pub delaunay: Check,
    /// [`Hypothesis::FullRank`].
    #[serde(deserialize_with = "typed::<witness::FullRank, _>")]
    pub full_rank: Check,
    /// [`Hypothesis::GenericPrestress`].
    #[serde(deserialize_with = "typed::<witness::GenericPrestress, _>")]
    pub generic_prestress: Check,
    /// [`Hypothesis::NoNewContacts`], present once a solve has moved the particles.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "typed_opt::<witness::NoNewContacts, _>"
    )]
    pub no_new_contacts: Option<Check>,
    /// [`Hypothesis::SequentialTriangles`].
    #[serde(deserialize_with = "typed::<witness::SequentialTriangles, _>")]
    pub sequential_triangles: Check,
    /// [`Hypothesis::Triangulation`].
    #[serde(deserialize_with = "typed::<witness::Triangulation, _>")]
    pub triangulation: Check,
}

impl Hypotheses {
    /// The check of `hypothesis` (`None` only for the standing assumption before a solve).
    pub fn get(&self, hypothesis: Hypothesis) -> Option<&Check> {
        Some(match hypothesis {
            Hypothesis::Triangulation => &self.triangulation,
            Hypothesis::Delaunay => &self.delaunay,
            Hypothesis::SequentialTriangles => &self.sequential_triangles,
            Hypothesis::BoundaryAdjacency => &self.boundary_adjacency,
            Hypothesis::CellConnected => &self.cell_connected,
            Hypothesis::Anchored => &self.anchored,
            Hypothesis::FullRank => &self.full_rank,
            Hypothesis::A1UnconstrainedInfeasible => &self.a1_unconstrained_infeasible,
            Hypothesis::A1Feasible => &self.a1_feasible,
            Hypothesis::A3Gaps => &self.a3_gaps,
            Hypothesis::GenericPrestress => &self.generic_prestress,
            Hypothesis::NoNewContacts => return self.no_new_contacts.as_ref(),
        })
    }

    /// The check named `word` (a name of the result JSON).
    pub fn by_name(&self, word: &str) -> Option<&Check> {
        Hypothesis::from_word(word).and_then(|h| self.get(h))
    }

    /// Every check present, in the alphabetical order of the names.
    pub fn iter(&self) -> impl Iterator<Item = (Hypothesis, &Check)> + '_ {
        BY_NAME
            .into_iter()
            .filter_map(move |h| self.get(h).map(|c| (h, c)))
    }

    /// The checks present.
    pub fn values(&self) -> impl Iterator<Item = &Check> + '_ {
        self.iter().map(|(_, c)| c)
    }

    /// The hypotheses whose check fails, in the order of [`Hypotheses::iter`].
    pub fn failed(&self) -> Vec<Hypothesis> {
        self.iter()
            .filter(|(_, c)| c.holds == Some(false))
            .map(|(h, _)| h)
            .collect()
    }
}

impl std::ops::Index<&str> for Hypotheses {
    type Output = Check;

    /// The check named `word`; panics for a name that is not one (as a map does).
    fn index(&self, word: &str) -> &Check {
        self.by_name(word)
            .unwrap_or_else(|| panic!("no hypothesis check named {word:?}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_round_trip_and_order_the_json() {
        let mut sorted = Hypothesis::ALL;
        sorted.sort_by_key(|h| h.word());
        assert_eq!(sorted, BY_NAME);
        for h in Hypothesis::ALL {
            assert_eq!(Hypothesis::from_word(h.word()), Some(h));
            assert_eq!(serde_json::to_value(h).unwrap(), h.word());
        }
        let check = |holds| Check {
            holds,
            witness: Witness::None,
            detail: String::new(),
        };
        let h = Hypotheses {
            a1_feasible: check(Some(true)),
            a1_unconstrained_infeasible: check(Some(true)),
            a3_gaps: check(Some(false)),
            anchored: check(None),
            boundary_adjacency: check(Some(true)),
            cell_connected: check(Some(true)),
            delaunay: check(Some(true)),
            full_rank: check(Some(true)),
            generic_prestress: check(Some(true)),
            no_new_contacts: None,
            sequential_triangles: check(Some(true)),
            triangulation: check(Some(false)),
        };
        let json = serde_json::to_value(&h).unwrap();
        let keys: Vec<&String> = json.as_object().unwrap().keys().collect();
        let iterated: Vec<&str> = h.iter().map(|(n, _)| n.word()).collect();
        assert_eq!(keys, iterated);
        assert_eq!(keys.len(), 11);
        assert_eq!(h.failed(), [Hypothesis::A3Gaps, Hypothesis::Triangulation]);
        assert_eq!(h["anchored"].holds, None);
        let back: Hypotheses = serde_json::from_value(json).unwrap();
        assert_eq!(back, h);
    }
}
