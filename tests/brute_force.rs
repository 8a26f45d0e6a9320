//! Brute force: random small problems solved by enumerating every active set.
//!
//! The problem `min |θ - dδ|²`, `θ = R z + a >= 0` is convex and strictly convex in θ, so its
//! minimizer θ* is unique, and θ* is the minimizer of the equality problem `θ_A = 0` for its
//! own active set A (the KKT conditions of the two problems coincide when λ is supported on
//! A). Every feasible equality minimizer has an objective >= the optimum. Hence: enumerate all
//! `2^m` subsets A of the `m <= 14` rows, solve each equality problem densely, keep the
//! feasible candidate with the smallest objective. That point is θ*. Nothing of granet's
//! solver is used: `R`, `a`, `dδ` are recomputed from positions, edges and group motions
//! (common::dense), the range of `R` comes from a nalgebra SVD, and each equality problem is a
//! projection in that range, done by Gram-Schmidt on the active rows along a depth-first walk
//! of the subsets (an inconsistent set prunes its whole subtree).

use granet::solver::Status;
use granet::State;
mod common;

use common::*;
use granet::scene::{ContactRule, ContactsSpec, Delta, GroupSpec, PackingSpec};
use granet::{Outcome, Scene};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// At most `2n = 6` unknowns (three interior disks).
const MAXN: usize = 6;

/// The brute-force answer.
struct BruteForce {
    /// `θ` on the rows of `R`.
    theta: Vec<f64>,
    /// `z`, when `R` has full column rank.
    z: Option<Vec<f64>>,
    /// Multipliers on the zero set, when its rows are independent (so λ is unique).
    lambda: Option<Vec<f64>>,
    /// Number of equality problems solved.
    leaves: usize,
}

struct Walk {
    /// Rows of `Q`, an orthonormal basis of range(R), `r` entries used.
    q: Vec<[f64; MAXN]>,
    r: usize,
    a: Vec<f64>,
    target: Vec<f64>,
    /// The unconstrained minimizer in `Q` coordinates, `Qᵀ(dδ - a)`.
    y0: [f64; MAXN],
    feasibility: f64,
    consistency: f64,
    best: Option<(f64, Vec<f64>)>,
    leaves: usize,
}

fn dot(x: &[f64; MAXN], y: &[f64; MAXN], r: usize) -> f64 {
    (0..r).map(|k| x[k] * y[k]).sum()
}

impl Walk {
    /// Depth-first over "row `idx` inactive / active"; `basis` holds orthonormal `w_k` with
    /// rhs `β_k` spanning the active constraints `Q_e · y = -a_e` chosen so far.
    fn dfs(&mut self, idx: usize, basis: &mut Vec<([f64; MAXN], f64)>) {
        if idx == self.a.len() {
            self.leaf(basis);
            return;
        }
        self.dfs(idx + 1, basis);
        let (mut g, mut b) = (self.q[idx], -self.a[idx]);
        for (w, beta) in basis.iter() {
            let c = dot(&g, w, self.r);
            for k in 0..self.r {
                g[k] -= c * w[k];
            }
            b -= c * beta;
        }
        let norm = dot(&g, &g, self.r).sqrt();
        if norm < 1e-9 {
            // Dependent on the rows already active: consistent or not, no new direction.
            if b.abs() <= self.consistency {
                self.dfs(idx + 1, basis);
            }
        } else {
            for x in g.iter_mut().take(self.r) {
                *x /= norm;
            }
            basis.push((g, b / norm));
            self.dfs(idx + 1, basis);
            basis.pop();
        }
    }

    /// The equality minimizer: the projection of `y0` onto `{w_k · y = β_k}`.
    fn leaf(&mut self, basis: &[([f64; MAXN], f64)]) {
        self.leaves += 1;
        let mut y = self.y0;
        for (w, beta) in basis {
            let c = dot(&self.y0, w, self.r) - beta;
            for k in 0..self.r {
                y[k] -= c * w[k];
            }
        }
        let mut theta = Vec::with_capacity(self.a.len());
        let mut objective = 0.0;
        for (e, q) in self.q.iter().enumerate() {
            let t = self.a[e] + dot(q, &y, self.r);
            if t < -self.feasibility {
                return;
            }
            objective += (t - self.target[e]).powi(2);
            theta.push(t);
        }
        if self.best.as_ref().is_none_or(|(f, _)| objective < *f) {
            self.best = Some((objective, theta));
        }
    }
}

/// Enumerates the active sets of the dense problem; `None` when no subset is feasible.
fn brute_force(dense: &Dense, scale: f64) -> Option<BruteForce> {
    let (m, n) = dense.r.shape();
    assert!(
        n <= MAXN && m <= 14,
        "{m} rows, {n} unknowns: too big to enumerate"
    );
    let svd = dense.r.clone().svd(true, true);
    let (u, vt) = (svd.u.as_ref().unwrap(), svd.v_t.as_ref().unwrap());
    let smax = svd.singular_values.max();
    let keep: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&k| svd.singular_values[k] > 1e-9 * smax)
        .collect();
    let r = keep.len();
    let mut q = vec![[0.0; MAXN]; m];
    for (e, row) in q.iter_mut().enumerate() {
        for (c, &k) in keep.iter().enumerate() {
            row[c] = u[(e, k)];
        }
    }
    let mut y0 = [0.0; MAXN];
    for (c, &k) in keep.iter().enumerate() {
        y0[c] = (0..m)
            .map(|e| u[(e, k)] * (dense.target[e] - dense.a[e]))
            .sum();
    }
    let big = dense
        .a
        .iter()
        .chain(dense.target.iter())
        .fold(scale, |x, y| x.max(y.abs()));
    let mut walk = Walk {
        q,
        r,
        a: dense.a.iter().copied().collect(),
        target: dense.target.iter().copied().collect(),
        y0,
        feasibility: 1e-12 * big,
        consistency: 1e-11 * big,
        best: None,
        leaves: 0,
    };
    walk.dfs(0, &mut Vec::new());
    let (_, theta) = walk.best.take()?;
    // z = V Σ⁻¹ y with y = Qᵀ(θ - a).
    let z = (r == n).then(|| {
        (0..n)
            .map(|col| {
                keep.iter()
                    .map(|&k| {
                        let y: f64 = (0..m).map(|e| u[(e, k)] * (theta[e] - dense.a[e])).sum();
                        vt[(k, col)] * y / svd.singular_values[k]
                    })
                    .sum()
            })
            .collect()
    });
    // λ on the zero set Z from R_Zᵀ λ_Z = Rᵀ(θ - dδ), when R_Z has independent rows.
    let zero: Vec<usize> = (0..m).filter(|&e| theta[e].abs() <= 1e-9 * big).collect();
    let lambda = if zero.is_empty() {
        Some(vec![0.0; m])
    } else {
        let rz = dense.r.select_rows(zero.iter());
        let g = dense.r.transpose() * (nalgebra::DVector::from_vec(theta.clone()) - &dense.target);
        let rzt = rz.transpose();
        let sv = rzt.singular_values();
        if zero.len() <= n && sv.min() > 1e-6 * sv.max() {
            let l = rzt.svd(true, true).solve(&g, 1e-12).expect("solve");
            let mut full = vec![0.0; m];
            for (k, &e) in zero.iter().enumerate() {
                full[e] = l[k];
            }
            Some(full)
        } else {
            None
        }
    };
    Some(BruteForce {
        theta,
        z,
        lambda,
        leaves: walk.leaves,
    })
}

/// A random small scene: `nb` boundary disks near a circle of radius 1.5, `ni` interior disks
/// inside radius 0.8, Delaunay edges (explicit, with random edges dropped, when there are more
/// than 14 or by a coin flip), random wall motions that shorten no boundary-boundary edge,
/// `δ` uniform in [1/2, 1] per edge.
fn random_scene(rng: &mut ChaCha8Rng, d: f64) -> Scene {
    loop {
        let nb = rng.random_range(4..=6);
        let ni = rng.random_range(2..=3);
        let mut pts: Vec<[f64; 3]> = Vec::new();
        for k in 0..nb {
            let phi = std::f64::consts::TAU * (k as f64 + rng.random_range(-0.3..0.3)) / nb as f64;
            let rad = rng.random_range(1.3..1.7);
            pts.push([rad * phi.cos(), rad * phi.sin(), 0.2]);
        }
        let mut tries = 0;
        while pts.len() < nb + ni && tries < 1000 {
            tries += 1;
            let p: [f64; 3] = [
                rng.random_range(-0.8..0.8),
                rng.random_range(-0.8..0.8),
                0.2,
            ];
            if p[0].hypot(p[1]) <= 0.8
                && pts.iter().all(|q| (p[0] - q[0]).hypot(p[1] - q[1]) > 0.45)
            {
                pts.push(p);
            }
        }
        if pts.len() < nb + ni {
            continue;
        }
        // Interior disks first or last at random, so that ids of both kinds interleave in the
        // canonical edge order.
        if rng.random_bool(0.5) {
            pts.rotate_left(nb);
        }
        let boundary: Vec<usize> = if pts[0][0].hypot(pts[0][1]) > 1.0 {
            (0..nb).collect()
        } else {
            (ni..ni + nb).collect()
        };
        let mut scene = explicit_scene(pts.clone(), vec![], vec![], d, Delta::Constant(0.75));
        scene.contacts = ContactsSpec {
            rule: ContactRule::Delaunay,
            tolerance: 1e-6,
            edges: None,
        };
        let built = granet::Built::new(&scene).expect("a valid packing");
        let mut edges = built.graph.edges().to_vec();
        if edges.len() > 14 || rng.random_bool(0.3) {
            // Drop random edges, keeping every particle on at least two.
            let mut guard = 0;
            while (edges.len() > 14 || (edges.len() > 9 && rng.random_bool(0.3))) && guard < 1000 {
                guard += 1;
                let k = rng.random_range(0..edges.len());
                let [i, j] = edges[k];
                let degree = |v: usize| edges.iter().filter(|e| e.contains(&v)).count();
                if degree(i) > 2 && degree(j) > 2 {
                    edges.remove(k);
                }
            }
            if edges.len() > 14 {
                continue;
            }
            scene.contacts = ContactsSpec {
                rule: ContactRule::Explicit,
                tolerance: 1e-6,
                edges: Some(edges.clone()),
            };
        }
        // Wall motions: radial in [-0.6, 1] and tangential in [-0.5, 0.5] times 0.05, one group
        // per disk, or two rigid groups with a small rotation; redrawn until no
        // boundary-boundary edge is shortened.
        let is_b = |i: usize| boundary.contains(&i);
        let mut groups = None;
        for _ in 0..200 {
            let g = random_groups(rng, &pts, &boundary);
            let motion = |i: usize| -> [f64; 2] {
                for spec in &g {
                    if spec.particles.as_ref().unwrap().contains(&i) {
                        let about = spec.about.unwrap();
                        let (dx, dy) = (pts[i][0] - about[0], pts[i][1] - about[1]);
                        return [
                            spec.translate[0] + spec.rotate * dy,
                            spec.translate[1] - spec.rotate * dx,
                        ];
                    }
                }
                unreachable!()
            };
            let group_of = |i: usize| {
                g.iter()
                    .position(|spec| spec.particles.as_ref().unwrap().contains(&i))
            };
            // Inside one rigid group a_e = 0; across groups ask for a clear a_e > 0.
            let ok = edges.iter().all(|&[i, j]| {
                if !(is_b(i) && is_b(j)) || group_of(i) == group_of(j) {
                    return true;
                }
                let (ui, uj) = (motion(i), motion(j));
                let (dx, dy) = (pts[j][0] - pts[i][0], pts[j][1] - pts[i][1]);
                (uj[0] - ui[0]) * dx + (uj[1] - ui[1]) * dy >= 1e-6 * dx.hypot(dy)
            });
            if ok {
                groups = Some(g);
                break;
            }
        }
        let Some(groups) = groups else { continue };
        scene.groups = groups;
        let delta: Vec<f64> = (0..edges.len())
            .map(|_| rng.random_range(0.5..=1.0))
            .collect();
        scene.model.delta = Delta::List(delta);
        return scene;
    }
}

fn random_groups(rng: &mut ChaCha8Rng, pts: &[[f64; 3]], boundary: &[usize]) -> Vec<GroupSpec> {
    let scale = 0.05;
    if rng.random_bool(0.25) {
        // Two rigid groups: the boundary split in two angular halves.
        let mut ids = boundary.to_vec();
        ids.sort_by(|&i, &j| {
            pts[i][1]
                .atan2(pts[i][0])
                .total_cmp(&pts[j][1].atan2(pts[j][0]))
        });
        let half = ids.len() / 2;
        let mut out = Vec::new();
        for (k, part) in [&ids[..half], &ids[half..]].iter().enumerate() {
            let c = [
                rng.random_range(-scale..scale),
                rng.random_range(-scale..scale),
            ];
            let about = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
            out.push(rigid(
                &format!("half{k}"),
                part.to_vec(),
                c,
                rng.random_range(-0.02..0.02),
                about,
            ));
        }
        out
    } else {
        boundary
            .iter()
            .map(|&i| {
                let (x, y) = (pts[i][0], pts[i][1]);
                let l = x.hypot(y);
                let (rad, tan) = (rng.random_range(-0.6..1.0), rng.random_range(-0.5..0.5));
                translated(
                    &format!("b{i}"),
                    vec![i],
                    [
                        scale * (rad * x / l - tan * y / l),
                        scale * (rad * y / l + tan * x / l),
                    ],
                )
            })
            .collect()
    }
}

/// Statistics over a campaign, for the failure messages and the summary line.
#[derive(Default, Debug)]
struct Tally {
    cases: usize,
    infeasible: usize,
    rank_deficient: usize,
    leaves: usize,
    solid: usize,
    broken: usize,
    undecided: usize,
    strict_active: usize,
    /// Certified route: answers verified, and not.
    verified: usize,
    unverified: usize,
    /// The largest length error relative to the comparison scale, and where.
    worst: f64,
    worst_case: String,
}

/// Displacements and elongations must agree within this fraction of the comparison scale.
const LENGTH_TOL: f64 = 1e-6;

/// `assert!` for functions that return `Result<(), String>`.
macro_rules! ensure {
    ($cond:expr, $($fmt:tt)+) => {
        let ok: bool = $cond;
        if !ok {
            return Err(format!($($fmt)+));
        }
    };
}

/// Compares granet with the brute force on one scene.
fn compare(scene: &Scene, label: &str, tally: &mut Tally) -> Result<(), String> {
    let out: Outcome = solve_any(scene);
    let dense = dense(&out);
    let s0 = wall_scale(&out);
    tally.cases += 1;
    let Some(bf) = brute_force(&dense, s0) else {
        tally.infeasible += 1;
        ensure!(
            out.report.status == Status::Infeasible,
            "{label}: no active set is feasible, granet says {:?}",
            out.report.status
        );
        return Ok(());
    };
    tally.leaves += bf.leaves;
    let report = &out.report;
    ensure!(
        report.status == Status::Optimal,
        "{label}: {} ({:?})",
        report.status,
        report.message
    );
    let k = kkt(&out);
    ensure!(
        k.primal <= 1e-7 && k.dual <= 1e-7 && k.complementarity <= 1e-7,
        "{label}: KKT residuals {k:?}"
    );
    // Lengths compare relative to the wall-motion scale, or to θ itself when the feasible set
    // lets θ grow toward dδ (interior disks that are not enclosed).
    let scale = bf.theta.iter().fold(s0, |m, t| m.max(t.abs()));
    let contacts = report.contacts.as_ref().expect("contacts");
    for (row, &e) in dense.edge.iter().enumerate() {
        let (got, want) = (contacts[e].elongation, bf.theta[row]);
        if (got - want).abs() / scale > tally.worst {
            tally.worst = (got - want).abs() / scale;
            tally.worst_case = format!("{label}, contact {e}");
        }
        ensure!(
            (got - want).abs() <= LENGTH_TOL * scale,
            "{label}: contact {e} elongation {got:e}, brute force {want:e} (scale {scale:e})"
        );
    }
    let u = u_of(report);
    match &bf.z {
        Some(z) => {
            for (k, &i) in dense.interior.iter().enumerate() {
                let err = (u[i][0] - z[2 * k])
                    .abs()
                    .max((u[i][1] - z[2 * k + 1]).abs());
                ensure!(
                    err <= LENGTH_TOL * scale,
                    "{label}: particle {i} u = {:?}, brute force ({:e}, {:e})",
                    u[i],
                    z[2 * k],
                    z[2 * k + 1]
                );
            }
        }
        None => tally.rank_deficient += 1,
    }
    let d = scene.model.d;
    for (row, &e) in dense.edge.iter().enumerate() {
        let t = bf.theta[row];
        let state = contacts[e].state;
        match state {
            State::Solid => tally.solid += 1,
            State::Broken => tally.broken += 1,
            _ => tally.undecided += 1,
        }
        if t.abs() <= 1e-9 * scale {
            ensure!(
                state != State::Broken,
                "{label}: contact {e} is broken but has θ = {t:e} in the brute force"
            );
        }
        if t > 1e-6 * scale {
            ensure!(
                state != State::Solid,
                "{label}: contact {e} is solid but has θ = {t:e} in the brute force"
            );
        }
        if t > 1e-3 * s0 {
            ensure!(
                state == State::Broken,
                "{label}: contact {e} is {state} but has θ = {t:e}, clearly open"
            );
        }
        if scene.solve.exact
            && out
                .report
                .solver
                .as_ref()
                .is_some_and(|s| s.certificate.verified)
        {
            // A verified answer decides every contact, and exactly: the brute force's dense
            // solves are good to ~1e-12 of the scale.
            ensure!(
                state == State::Solid || state == State::Broken,
                "{label}: contact {e} is {state} in a verified answer"
            );
            if t > 1e-9 * scale {
                ensure!(
                    state == State::Broken,
                    "{label}: contact {e} is {state} in a verified answer, brute force θ = {t:e}"
                );
            }
            if t.abs() <= 1e-13 * scale {
                ensure!(
                    state == State::Solid,
                    "{label}: contact {e} is {state} in a verified answer, brute force θ = {t:e}"
                );
            }
        }
        if let Some(lambda) = &bf.lambda {
            // The scaled multiplier λ̃ = λ / d is O(1) when the contact carries load.
            let lt = lambda[row] / d;
            if lt > 1e-3 {
                tally.strict_active += 1;
                ensure!(
                    state == State::Solid,
                    "{label}: contact {e} is {state} but has a unique multiplier λ/d = {lt:e}"
                );
                let mu = lambda[row] / d.powi(3);
                let got = contacts[e].reaction;
                ensure!(
                    (got - mu).abs() <= 1e-5 * mu,
                    "{label}: contact {e} reaction {got:e}, brute force {mu:e}"
                );
            }
        }
    }
    if scene.solve.exact {
        match report.solver.as_ref().map(|s| s.certificate.verified) {
            Some(true) => tally.verified += 1,
            _ => tally.unverified += 1,
        }
    }
    Ok(())
}

/// Like `solve`, but an infeasible run is an answer too.
fn solve_any(scene: &Scene) -> Outcome {
    granet::run_detailed(scene)
        .unwrap_or_else(|e| panic!("run failed: {e}\n{}", scene.to_toml_string()))
}

fn campaign(seed: u64, d: f64, cases: usize) -> Tally {
    campaign_in(seed, d, cases, false)
}

fn campaign_in(seed: u64, d: f64, cases: usize, exact: bool) -> Tally {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut tally = Tally::default();
    for k in 0..cases {
        let mut scene = random_scene(&mut rng, d);
        scene.solve.exact = exact;
        let label = format!("seed {seed}, d = {d}, case {k}");
        if let Err(message) = compare(&scene, &label, &mut tally) {
            let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
                .join(format!("brute_force-seed{seed}-case{k}.toml"));
            std::fs::write(&path, scene.to_toml_string()).expect("write the counterexample");
            panic!("{message}\n(scene written to {})", path.display());
        }
    }
    eprintln!("d = {d}: {tally:?}");
    // The campaign must exercise both kinds of contact and mostly decided ones.
    assert!(tally.solid > 0 && tally.broken > 0, "{tally:?}");
    tally
}

#[test]
fn random_scenes_d_small() {
    campaign(11, 0.1, 40);
}

#[test]
fn random_scenes_d_1() {
    campaign(12, 1.0, 40);
}

#[test]
fn random_scenes_d_10() {
    campaign(13, 10.0, 40);
}

#[test]
fn random_scenes_d_1000() {
    let tally = campaign(14, 1e3, 40);
    assert!(tally.strict_active > 0, "{tally:?}");
}

/// The certified route against the brute force: every feasible case verified, every contact decided
/// and equal to the enumeration's (the same random scenes as the interior-point campaigns).
#[test]
fn exact_mode_matches_the_brute_force() {
    for (seed, d) in [(11, 0.1), (12, 1.0), (13, 10.0), (14, 1e3)] {
        let tally = campaign_in(seed, d, 40, true);
        assert_eq!(tally.unverified, 0, "d = {d}: {tally:?}");
        assert_eq!(tally.undecided, 0, "d = {d}: {tally:?}");
    }
}

/// The brute force itself, on the hand-solved fixtures (tests/hand_solvable.rs): it must
/// reproduce the hand answers, and granet must agree with it.
#[test]
fn brute_force_reproduces_hand_answers() {
    let eps = 0.01;
    let mut delta = vec![0.5; 12];
    delta[0] = 1.0;
    let ring = hex_ring_scene(1.0, Delta::List(delta), |x| [eps * x[0], eps * x[1]]);
    let out = solve(&ring);
    let bf = brute_force(&dense(&out), eps).expect("feasible");
    let z = bf.z.expect("full rank");
    assert!((z[0] + eps).abs() < 1e-12 && z[1].abs() < 1e-12, "{z:?}");
    let lambda = bf.lambda.expect("unique multipliers");
    assert!((lambda[3] - (0.5 - 3.0 * eps)).abs() < 1e-12, "{lambda:?}");

    let mut delta = vec![0.5; 19];
    delta[0] = 1.0;
    let pair = pair_scene(1.0, Delta::List(delta), |x| [eps * x[0], eps * x[1]]);
    let out = solve(&pair);
    let bf = brute_force(&dense(&out), eps).expect("feasible");
    let z = bf.z.expect("full rank");
    let want = [-1.5 * eps, 0.0, 1.5 * eps, 0.0];
    for k in 0..4 {
        assert!((z[k] - want[k]).abs() < 1e-12, "{z:?}");
    }
    assert!(bf.leaves > 0 && bf.leaves <= 1 << 11);

    let mut tally = Tally::default();
    compare(&ring, "ring", &mut tally).unwrap();
    compare(&pair, "pair", &mut tally).unwrap();
    compare(&squeeze_scene(0.01), "squeeze", &mut tally).unwrap();
    assert_eq!(tally.infeasible, 1);
}

/// The generator of the campaigns is not degenerate: at most 14 edges, interior disks present,
/// enough rows per case, both contact rules used.
#[test]
fn random_scenes_are_nontrivial() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut rows = 0;
    let mut delaunay = 0;
    for _ in 0..40 {
        let scene = random_scene(&mut rng, 1.0);
        let built = granet::Built::new(&scene).expect("valid");
        assert!(built.graph.edge_count() <= 14);
        assert!(!built.boundary.interior.is_empty());
        rows += built
            .graph
            .edges()
            .iter()
            .filter(|&&[i, j]| !built.boundary.is_boundary(i) || !built.boundary.is_boundary(j))
            .count();
        delaunay += usize::from(scene.contacts.rule == ContactRule::Delaunay);
        let PackingSpec { particles, .. } = &scene.packing;
        assert!(particles.as_ref().unwrap().len() >= 6);
    }
    assert!(rows >= 40 * 6, "too few rows per case: {rows}");
    assert!(
        delaunay > 0 && delaunay < 40,
        "both rules must occur: {delaunay}"
    );
}

/// A scene of the campaign's kind (seed 11, d = 0.1, case 15 of an earlier generator): three
/// interior disks, two rigid wall groups with small rotations; disk 0 sits almost on the line
/// through its two solid contacts, so it slides far (|u_0| ≈ 1.7, 40 wall scales).
fn almost_solved_scene() -> Scene {
    let particles = vec![
        [-0.5190505856380276, 0.2503361560763069, 0.2],
        [0.3876552289189725, 0.12087925600616634, 0.2],
        [-0.05374881198800696, 0.6022816450916537, 0.2],
        [1.5518583848622995, 0.13079595541203629, 0.2],
        [0.3505883872765284, 1.5689885450418741, 0.2],
        [-0.761103489154983, 1.4193226153322318, 0.2],
        [-1.2670041469289821, 0.34553935788522555, 0.2],
        [-0.3954295658014354, -1.508154627043142, 0.2],
        [1.159861592405391, -1.1215904940393773, 0.2],
    ];
    let edges = vec![
        [0, 1],
        [0, 6],
        [0, 7],
        [1, 2],
        [1, 3],
        [1, 4],
        [1, 7],
        [1, 8],
        [2, 4],
        [2, 5],
        [3, 4],
        [3, 8],
        [5, 6],
        [7, 8],
    ];
    let groups = vec![
        rigid(
            "half0",
            vec![7, 8, 3],
            [-0.015641054924710775, -0.029915846111691805],
            0.0021932460672725723,
            [0.21533623895952259, 0.8211206028212685],
        ),
        rigid(
            "half1",
            vec![4, 5, 6],
            [0.015335823968835705, 0.019678772449457926],
            -0.0024644596916662924,
            [0.050553125716715996, 0.59563976781196],
        ),
    ];
    let delta = vec![
        0.8167186409527595,
        0.988378391187509,
        0.8216295237437597,
        0.6634328463274728,
        0.7670617770884701,
        0.9789438257083437,
        0.9608843407419628,
        0.7868298451729202,
        0.9021859428487967,
        0.5234225328922825,
        0.9572283136594054,
        0.8118954556370913,
        0.5473162775321673,
        0.670872075392261,
    ];
    explicit_scene(particles, edges, groups, 0.1, Delta::List(delta))
}

/// A scene of the campaign's kind (seed 12, d = 1, case 22 of an earlier generator): two
/// interior disks among four walls, Delaunay edges; contact (1,4) is open by only
/// θ ≈ 6.1e-6 (1.3e-4 wall scales) with λ = 0, a near-degenerate pair.
fn near_degenerate_scene() -> Scene {
    let particles = vec![
        [1.5134427429480637, 0.478818144760825, 0.2],
        [0.00012196464576269192, 1.523872868420438, 0.2],
        [-1.2879030809738725, 0.20805624939294887, 0.2],
        [-0.6742879471172011, -1.4428237499262635, 0.2],
        [-0.34787103770710426, 0.27486789218193275, 0.2],
        [0.6222739149375542, -0.11675519082113828, 0.2],
    ];
    let motions = [
        [0.04112899656562474, -0.006612746718832337],
        [-0.00267143382767176, 0.01501688498111197],
        [-0.013185509665525863, -0.003952300370029434],
        [-0.015234456496027156, -0.04406508251054344],
    ];
    let groups = (0..4)
        .map(|i| translated(&format!("b{i}"), vec![i], motions[i]))
        .collect();
    let delta = vec![
        0.9212231822473752,
        0.5718416531360164,
        0.9570832108013623,
        0.9532672118084383,
        0.9592617348572154,
        0.615270160130083,
        0.576972236276231,
        0.6110862524521566,
        0.7599028812864279,
        0.6015225214543154,
        0.8457851079985268,
    ];
    let mut scene = explicit_scene(particles, vec![], groups, 1.0, Delta::List(delta));
    scene.contacts = ContactsSpec {
        rule: ContactRule::Delaunay,
        tolerance: 1e-6,
        edges: None,
    };
    scene
}

/// Both regression scenes agree with the brute force at the tolerances where clarabel
/// converges well (this test guards the fixtures: the brute force and granet agree at 1e-14).
#[test]
fn regression_scenes_agree_at_tolerance_1e_14() {
    for (name, mut scene) in [
        ("almost_solved", almost_solved_scene()),
        ("near_degenerate", near_degenerate_scene()),
    ] {
        scene.solve.tolerance = 1e-14;
        scene.solve.form = granet::scene::QpForm::Reduced;
        compare(&scene, name, &mut Tally::default()).unwrap();
    }
}

/// Asking for more accuracy must not give less. With the lifted form (the default), clarabel
/// stops after 9 iterations with `AlmostSolved` at tolerance 1e-12 and 1e-14 on this scene;
/// The lifted form alone ends `AlmostSolved` at 1e-12 with the answer off by 5.7e-2 wall scales
/// on contact 3; `solve_qp` then tries the reduced form, which solves it at every tolerance.
/// (The default solver, granet's interior point first, is compared too.)
#[test]
fn tighter_tolerance_never_degrades_the_answer() {
    let mut scene = almost_solved_scene();
    for tolerance in [1e-10, 1e-12, 1e-14] {
        scene.solve.tolerance = tolerance;
        let label = format!("almost_solved at tolerance {tolerance:e}");
        compare(&scene, &label, &mut Tally::default()).unwrap();
        let mut scene = scene.clone();
        scene.solve.solver = granet::scene::Solver::Clarabel;
        scene.solve.exact = false;
        compare(&scene, &label, &mut Tally::default()).unwrap();
        let out = solve(&scene);
        let own = out.report.solver.as_ref().unwrap();
        assert!(
            own.status.starts_with("Solved"),
            "{label}: a reduced-accuracy stop is not optimal: {}",
            own.status
        );
    }
}

/// At tolerance 1e-10 the interior-point output is off by 3.4e-5 of the wall scale on this
/// scene (lifted form; 4.6e-6 reduced), shrinking only like √tolerance: one near-degenerate
/// contact (θ = 1.3e-4 wall scales, λ = 0) slows the convergence of the whole solution. The
/// certified route identifies the active set and solves on it to rounding, so it must agree with
/// the brute force to the comparison's 1e-6, with a verified certificate.
#[test]
fn near_degenerate_scene_is_accurate_at_tolerance_1e_10() {
    for form in [
        granet::scene::QpForm::Lifted,
        granet::scene::QpForm::Reduced,
    ] {
        let mut scene = near_degenerate_scene();
        scene.solve.form = form;
        scene.solve.exact = true;
        let report = granet::run(&scene).unwrap();
        let certificate = &report.solver.as_ref().unwrap().certificate;
        assert!(certificate.verified, "{form:?}: {certificate:?}");
        compare(
            &scene,
            &format!("near_degenerate, {form:?}"),
            &mut Tally::default(),
        )
        .unwrap();
    }
}
