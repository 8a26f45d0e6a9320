//! Micro-bands: the broken contacts of an answer grouped into connected sets (two broken
//! contacts are connected when they share a particle), each with its size and extent.

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

/// A micro-band: broken contacts connected through shared particles, with its extent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Band {
    /// Broken contacts in the band.
    pub size: usize,
    /// Particles the band touches.
    pub particles: usize,
    /// Extent of the band's contact midpoints along its principal axis.
    pub length: f64,
    /// Extent across it.
    pub width: f64,
    /// Angle of the principal axis from the x axis, degrees in `(-90, 90]`.
    pub orientation: f64,
}

/// The bands of at least two broken contacts among `broken` (pairs of particle ids), largest
/// first, their extent measured on the contact midpoints at `centres`.
///
/// # Runtime
/// `O(B α(N) + B log B)` for `B` broken contacts.
pub fn bands(centres: &[Point2<f64>], broken: &[[usize; 2]]) -> Vec<Band> {
    let mut parent: Vec<usize> = (0..centres.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for &[i, j] in broken {
        let (a, b) = (root(&mut parent, i), root(&mut parent, j));
        if a != b {
            parent[a.max(b)] = a.min(b);
        }
    }
    let mut by_root: Vec<(usize, [usize; 2])> = broken
        .iter()
        .map(|&[i, j]| (root(&mut parent, i), [i, j]))
        .collect();
    by_root.sort_unstable();
    let mut out = Vec::new();
    for chunk in by_root.chunk_by(|a, b| a.0 == b.0) {
        if chunk.len() < 2 {
            continue;
        }
        let mids: Vec<Point2<f64>> = chunk
            .iter()
            .map(|(_, [i, j])| nalgebra::center(&centres[*i], &centres[*j]))
            .collect();
        let mut particles: Vec<usize> = chunk.iter().flat_map(|(_, e)| *e).collect();
        particles.sort_unstable();
        particles.dedup();
        out.push(extent(&mids, chunk.len(), particles.len()));
    }
    out.sort_by(|a, b| b.size.cmp(&a.size).then(b.length.total_cmp(&a.length)));
    out
}

/// A band's principal axis (of the midpoints' covariance) and its extent along and across it.
fn extent(mids: &[Point2<f64>], size: usize, particles: usize) -> Band {
    let n = mids.len() as f64;
    let (mx, my) = (
        mids.iter().map(|p| p.x).sum::<f64>() / n,
        mids.iter().map(|p| p.y).sum::<f64>() / n,
    );
    let (mut xx, mut xy, mut yy) = (0.0, 0.0, 0.0);
    for p in mids {
        let (dx, dy) = (p.x - mx, p.y - my);
        xx += dx * dx;
        xy += dx * dy;
        yy += dy * dy;
    }
    let angle = 0.5 * (2.0 * xy).atan2(xx - yy);
    let (c, s) = (angle.cos(), angle.sin());
    let (mut lo, mut hi, mut lo_t, mut hi_t) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in mids {
        let (dx, dy) = (p.x - mx, p.y - my);
        let along = c * dx + s * dy;
        let across = -s * dx + c * dy;
        lo = lo.min(along);
        hi = hi.max(along);
        lo_t = lo_t.min(across);
        hi_t = hi_t.max(across);
    }
    let mut degrees = angle.to_degrees();
    if degrees <= -90.0 {
        degrees += 180.0;
    }
    Band {
        size,
        particles,
        length: hi - lo,
        width: hi_t - lo_t,
        orientation: degrees,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A diagonal chain of broken contacts is one band along 45°, of no width; an isolated
    /// broken contact is no band.
    #[test]
    fn a_diagonal_chain_is_one_band_along_it() {
        let centres: Vec<Point2<f64>> = (0..6)
            .map(|k| Point2::new(k as f64, k as f64))
            .chain([Point2::new(10.0, 0.0), Point2::new(11.0, 0.0)])
            .collect();
        let broken = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [6, 7]];
        let found = bands(&centres, &broken);
        assert_eq!(found.len(), 1);
        let band = &found[0];
        assert_eq!((band.size, band.particles), (5, 6));
        assert!(
            (band.orientation - 45.0).abs() < 1e-9,
            "{}",
            band.orientation
        );
        assert!((band.length - 4.0 * 2f64.sqrt()).abs() < 1e-9);
        assert!(band.width.abs() < 1e-9);
    }
}
