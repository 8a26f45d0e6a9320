//! Particles: centres and radii, given or generated, validated once.

use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::model::scene::{Generator, PackingSpec, Side};

/// Validated particles: finite centres, positive radii, no two centres equal.
#[derive(Debug, Clone, PartialEq)]
pub struct Packing {
    /// Centres `x_i`, by id.
    pub centres: Vec<Point2<f64>>,
    /// Radii `a_i`, by id.
    pub radii: Vec<f64>,
    /// For generated rectangular packings, `(row, column, columns)` of every particle.
    pub lattice: Option<Lattice>,
}

/// Where each particle of a generated packing sits in its rectangle of rows and columns.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Lattice {
    /// Disks per row.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
}

impl Lattice {
    /// The ids on one side (see [`Side`]): left and right leave out the first and last rows, so
    /// that the four sides are disjoint.
    pub fn side(&self, side: Side) -> Vec<usize> {
        let (nx, ny) = (self.nx, self.ny);
        match side {
            Side::Bottom => (0..nx).collect(),
            Side::Top => ((ny - 1) * nx..ny * nx).collect(),
            Side::Left => (1..ny - 1).map(|r| r * nx).collect(),
            Side::Right => (1..ny - 1).map(|r| r * nx + nx - 1).collect(),
        }
    }
}

impl Packing {
    /// Validates given particles.
    ///
    /// # Runtime
    /// `O(N log N)` (duplicate centres are found by sorting).
    pub fn new(centres: Vec<Point2<f64>>, radii: Vec<f64>) -> Result<Self> {
        let packing = Packing {
            centres,
            radii,
            lattice: None,
        };
        packing.sanity_check()?;
        Ok(packing)
    }

    /// Builds the packing of a scene's `[packing]` section.
    pub fn from_spec(spec: &PackingSpec) -> Result<Self> {
        match (&spec.particles, &spec.generator) {
            (Some(list), None) => Packing::new(
                list.iter().map(|p| Point2::new(p[0], p[1])).collect(),
                list.iter().map(|p| p[2]).collect(),
            ),
            (None, Some(generator)) => {
                let packing = generate(generator);
                packing.sanity_check()?;
                Ok(packing)
            }
            _ => Err(Error::field(
                "packing",
                "give exactly one of `particles` or `generator`",
            )),
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.centres.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// The smallest radius.
    pub fn min_radius(&self) -> f64 {
        self.radii.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// A length scale of the packing: the mean radius.
    pub fn mean_radius(&self) -> f64 {
        self.radii.iter().sum::<f64>() / self.len().max(1) as f64
    }

    /// Checks the invariants: equal lengths, finite centres, positive radii, distinct centres.
    pub fn sanity_check(&self) -> Result<()> {
        if self.centres.len() != self.radii.len() {
            return Err(Error::field(
                "packing",
                format!(
                    "{} centres but {} radii",
                    self.centres.len(),
                    self.radii.len()
                ),
            ));
        }
        if self.centres.is_empty() {
            return Err(Error::field("packing.particles", "the list is empty"));
        }
        for (i, (c, &r)) in self.centres.iter().zip(&self.radii).enumerate() {
            if !c.x.is_finite() || !c.y.is_finite() {
                let value = if c.x.is_finite() { c.y } else { c.x };
                return Err(Error::NotFinite {
                    field: format!("particle {i} centre"),
                    value,
                });
            }
            for v in [c.x, c.y] {
                if spade::validate_coordinate(v).is_err() {
                    return Err(Error::field(
                        format!("particle {i} centre"),
                        format!(
                            "{v:e} is outside the range of the exact geometric predicates \
                             (|x| = 0 or between 1.8e-43 and 3.2e60)"
                        ),
                    ));
                }
            }
            if !r.is_finite() {
                return Err(Error::NotFinite {
                    field: format!("particle {i} radius"),
                    value: r,
                });
            }
            if r <= 0.0 {
                return Err(Error::NonPositiveRadius {
                    particle: i,
                    radius: r,
                });
            }
        }
        let mut order: Vec<usize> = (0..self.len()).collect();
        // `+ 0.0` turns -0.0 into 0.0, so that equal centres sort next to each other.
        order.sort_by(|&a, &b| {
            let (p, q) = (self.centres[a], self.centres[b]);
            (p.x + 0.0)
                .total_cmp(&(q.x + 0.0))
                .then((p.y + 0.0).total_cmp(&(q.y + 0.0)))
                .then(a.cmp(&b))
        });
        for w in order.windows(2) {
            let (p, q) = (self.centres[w[0]], self.centres[w[1]]);
            if p == q {
                return Err(Error::DuplicateCentre {
                    first: w[0].min(w[1]),
                    second: w[0].max(w[1]),
                    x: p.x,
                    y: p.y,
                });
            }
        }
        Ok(())
    }
}

/// Generates a packing. Generated centres are distinct by construction (jitter < half a spacing).
fn generate(generator: &Generator) -> Packing {
    match *generator {
        Generator::Hex {
            nx,
            ny,
            radius,
            jitter,
            seed,
            polydispersity,
        } => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let spacing = 2.0 * radius;
            let row_height = spacing * 3f64.sqrt() / 2.0;
            let mut centres = Vec::with_capacity(nx * ny);
            let mut radii = Vec::with_capacity(nx * ny);
            for row in 0..ny {
                let shift = if row % 2 == 1 { 0.5 * spacing } else { 0.0 };
                for col in 0..nx {
                    let mut c = Point2::new(col as f64 * spacing + shift, row as f64 * row_height);
                    if jitter > 0.0 {
                        // Uniform in a disk of radius jitter * spacing.
                        let rho = jitter * spacing * rng.random::<f64>().sqrt();
                        let phi = std::f64::consts::TAU * rng.random::<f64>();
                        c += nalgebra::Vector2::new(rho * phi.cos(), rho * phi.sin());
                    }
                    centres.push(c);
                    let r = if polydispersity > 0.0 {
                        radius * (1.0 + polydispersity * (2.0 * rng.random::<f64>() - 1.0))
                    } else {
                        radius
                    };
                    radii.push(r);
                }
            }
            Packing {
                centres,
                radii,
                lattice: Some(Lattice { nx, ny }),
            }
        }
    }
}
