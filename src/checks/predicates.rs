//! Exact geometric predicates: `orient2d` and `incircle` with Shewchuk's floating-point filter
//! and an exact expansion-arithmetic fallback.
//!
//! spade decides its own triangulations with exact predicates (through the `robust` crate) but
//! does not export them, so the checks carry their own: the fast path is the usual determinant
//! with Shewchuk's a-priori error bound; when the bound cannot certify the sign the determinant
//! is re-evaluated exactly as a sum of non-overlapping floating-point expansions. The sign is
//! exact for any finite coordinates whose products neither overflow nor underflow (|x| between
//! about 1e-140 and 1e140, or zero), far beyond any packing.

use nalgebra::Point2;

/// Half an ulp of 1: the relative rounding error of one operation.
const EPS: f64 = f64::EPSILON * 0.5;
const CCW_ERRBOUND: f64 = (3.0 + 16.0 * EPS) * EPS;
const ICC_ERRBOUND: f64 = (10.0 + 96.0 * EPS) * EPS;

/// The sign of `orient2d(a, b, c)`: `> 0` when `a, b, c` turn counter-clockwise, `< 0`
/// clockwise, `0` exactly when they are collinear. Returns `1`, `-1` or `0`.
///
/// # Examples
/// ```
/// use nalgebra::Point2;
/// use granet::unstable::checks::predicates::orient2d;
/// let (a, b) = (Point2::new(0.1, 0.1), Point2::new(0.3, 0.3));
/// assert_eq!(orient2d(&a, &b, &Point2::new(0.2, 0.2)), 0);
/// assert_eq!(orient2d(&a, &b, &Point2::new(0.0, 1.0)), 1);
/// ```
///
/// # Runtime
/// `O(1)`: a handful of flops, exact fallback only for (nearly) collinear input.
pub fn orient2d(a: &Point2<f64>, b: &Point2<f64>, c: &Point2<f64>) -> i8 {
    let detleft = (a.x - c.x) * (b.y - c.y);
    let detright = (a.y - c.y) * (b.x - c.x);
    let det = detleft - detright;
    let detsum = if detleft > 0.0 {
        if detright <= 0.0 {
            return sign(det);
        }
        detleft + detright
    } else if detleft < 0.0 {
        if detright >= 0.0 {
            return sign(det);
        }
        -detleft - detright
    } else {
        return sign(det);
    };
    let bound = CCW_ERRBOUND * detsum;
    if det >= bound || -det >= bound {
        return sign(det);
    }
    orient2d_exact(a, b, c)
}

/// The sign of `incircle(a, b, c, d)`: for counter-clockwise `a, b, c`, `1` when `d` is strictly
/// inside their circumcircle, `-1` strictly outside, `0` exactly on it (cocircular).
///
/// # Examples
/// ```
/// use nalgebra::Point2;
/// use granet::unstable::checks::predicates::incircle;
/// let p = |x, y| Point2::new(x, y);
/// let (a, b, c) = (p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0));
/// assert_eq!(incircle(&a, &b, &c, &p(0.0, 1.0)), 0);
/// assert_eq!(incircle(&a, &b, &c, &p(0.5, 0.5)), 1);
/// ```
///
/// # Runtime
/// `O(1)`; the exact fallback (cocircular or nearly so) costs a few thousand flops.
pub fn incircle(a: &Point2<f64>, b: &Point2<f64>, c: &Point2<f64>, d: &Point2<f64>) -> i8 {
    let (adx, ady) = (a.x - d.x, a.y - d.y);
    let (bdx, bdy) = (b.x - d.x, b.y - d.y);
    let (cdx, cdy) = (c.x - d.x, c.y - d.y);
    let bdxcdy = bdx * cdy;
    let cdxbdy = cdx * bdy;
    let alift = adx * adx + ady * ady;
    let cdxady = cdx * ady;
    let adxcdy = adx * cdy;
    let blift = bdx * bdx + bdy * bdy;
    let adxbdy = adx * bdy;
    let bdxady = bdx * ady;
    let clift = cdx * cdx + cdy * cdy;
    let det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * alift
        + (cdxady.abs() + adxcdy.abs()) * blift
        + (adxbdy.abs() + bdxady.abs()) * clift;
    let bound = ICC_ERRBOUND * permanent;
    if det > bound || -det > bound {
        return sign(det);
    }
    incircle_exact(a, b, c, d)
}

fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

fn orient2d_exact(a: &Point2<f64>, b: &Point2<f64>, c: &Point2<f64>) -> i8 {
    // (ax - cx)(by - cy) - (ay - cy)(bx - cx), expanded into six exact products.
    let terms = [
        (a.x, b.y),
        (-a.x, c.y),
        (-c.x, b.y),
        (-a.y, b.x),
        (a.y, c.x),
        (c.y, b.x),
    ];
    let mut sum: Vec<f64> = Vec::with_capacity(12);
    for (p, q) in terms {
        let (hi, lo) = two_product(p, q);
        sum = expansion_sum(&sum, &[lo, hi]);
    }
    expansion_sign(&sum)
}

fn incircle_exact(a: &Point2<f64>, b: &Point2<f64>, c: &Point2<f64>, d: &Point2<f64>) -> i8 {
    let diff = |p: f64, q: f64| -> Vec<f64> {
        let (hi, lo) = two_sum(p, -q);
        compact(&[lo, hi])
    };
    let (adx, ady) = (diff(a.x, d.x), diff(a.y, d.y));
    let (bdx, bdy) = (diff(b.x, d.x), diff(b.y, d.y));
    let (cdx, cdy) = (diff(c.x, d.x), diff(c.y, d.y));
    let cross = |px: &[f64], py: &[f64], qx: &[f64], qy: &[f64]| -> Vec<f64> {
        let left = expansion_product(px, qy);
        let right = negate(&expansion_product(qx, py));
        expansion_sum(&left, &right)
    };
    let lift =
        |x: &[f64], y: &[f64]| expansion_sum(&expansion_product(x, x), &expansion_product(y, y));
    let bc = cross(&bdx, &bdy, &cdx, &cdy);
    let ca = cross(&cdx, &cdy, &adx, &ady);
    let ab = cross(&adx, &ady, &bdx, &bdy);
    let det = expansion_sum(
        &expansion_sum(
            &expansion_product(&lift(&adx, &ady), &bc),
            &expansion_product(&lift(&bdx, &bdy), &ca),
        ),
        &expansion_product(&lift(&cdx, &cdy), &ab),
    );
    expansion_sign(&det)
}

/// `a + b = hi + lo` exactly.
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let x = a + b;
    let bv = x - a;
    let av = x - bv;
    (x, (a - av) + (b - bv))
}

/// `a * b = hi + lo` exactly (with a fused multiply-add).
fn two_product(a: f64, b: f64) -> (f64, f64) {
    let x = a * b;
    (x, a.mul_add(b, -x))
}

fn compact(e: &[f64]) -> Vec<f64> {
    e.iter().copied().filter(|&x| x != 0.0).collect()
}

fn negate(e: &[f64]) -> Vec<f64> {
    e.iter().map(|&x| -x).collect()
}

/// Adds a scalar to a non-overlapping expansion (increasing magnitude), zero components dropped.
fn grow_expansion(e: &[f64], b: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(e.len() + 1);
    let mut q = b;
    for &x in e {
        let (sum, err) = two_sum(q, x);
        if err != 0.0 {
            out.push(err);
        }
        q = sum;
    }
    if q != 0.0 || out.is_empty() {
        out.push(q);
    }
    out
}

fn expansion_sum(e: &[f64], f: &[f64]) -> Vec<f64> {
    let mut out = compact(e);
    for &x in f {
        if x != 0.0 {
            out = grow_expansion(&out, x);
        }
    }
    out
}

/// `e * b` for a scalar `b` (Shewchuk's scale-expansion, zero components dropped).
fn scale_expansion(e: &[f64], b: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(2 * e.len());
    let mut terms = e.iter().copied().filter(|&x| x != 0.0);
    let Some(first) = terms.next() else {
        return Vec::new();
    };
    let (mut q, lo) = two_product(first, b);
    if lo != 0.0 {
        out.push(lo);
    }
    for x in terms {
        let (p1, p0) = two_product(x, b);
        let (sum, err) = two_sum(q, p0);
        if err != 0.0 {
            out.push(err);
        }
        let (sum2, err2) = two_sum(p1, sum);
        if err2 != 0.0 {
            out.push(err2);
        }
        q = sum2;
    }
    if q != 0.0 {
        out.push(q);
    }
    out
}

fn expansion_product(e: &[f64], f: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for &b in f {
        if b != 0.0 {
            out = expansion_sum(&out, &scale_expansion(e, b));
        }
    }
    out
}

/// The sign of an expansion: that of its largest (last non-zero) component.
fn expansion_sign(e: &[f64]) -> i8 {
    e.iter().rev().find(|&&x| x != 0.0).map_or(0, |&x| sign(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> Point2<f64> {
        Point2::new(x, y)
    }

    #[test]
    fn orient_near_collinear_is_exact() {
        // Points on the line y = x shifted by one ulp: the naive determinant rounds to zero or
        // the wrong sign, the exact fallback does not.
        let a = p(0.5, 0.5);
        let b = p(12.0, 12.0);
        for k in 0..64 {
            let x = 0.5 + k as f64 * f64::EPSILON;
            let c = p(x, x);
            assert_eq!(orient2d(&a, &b, &c), 0, "exactly collinear at k={k}");
            let above = p(x, f64::from_bits(x.to_bits() + 1));
            assert_eq!(orient2d(&a, &b, &above), 1);
            let below = p(x, f64::from_bits(x.to_bits() - 1));
            assert_eq!(orient2d(&a, &b, &below), -1);
        }
    }

    #[test]
    fn incircle_cocircular_and_perturbed() {
        let (a, b, c) = (p(0.1, 0.0), p(1.1, 0.0), p(1.1, 1.0));
        let d = p(0.1, 1.0);
        assert_eq!(incircle(&a, &b, &c, &d), 0);
        assert_eq!(
            incircle(&a, &b, &c, &p(0.1, f64::from_bits(1.0f64.to_bits() - 1))),
            1
        );
        assert_eq!(
            incircle(&a, &b, &c, &p(0.1, f64::from_bits(1.0f64.to_bits() + 1))),
            -1
        );
        // Exact expansions agree with a rational check: circle through three lattice points.
        assert_eq!(incircle_exact(&a, &b, &c, &d), 0);
        assert_eq!(orient2d_exact(&a, &b, &c), 1);
    }
}
