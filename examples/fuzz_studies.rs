//! Studies behind docs/FINDINGS.md that a campaign alone does not give.
//!
//! - `critical-d`: the smallest d (in spacings) at which the conclusion (Theorem 5.1 and the ρ
//!   bound) holds on regular scenes, by lattice size, 8 seeds each;
//! - `shear-control`: the walls of `granet fuzz --drop generic_prestress` (only the top wall
//!   moves, sheared by 1.2..1.7 times its lift) on generic scenes (jitter, random δ), to tell
//!   the effect of the non-generic pre-stress from that of the walls;
//! - `clusters`: the rigid clusters of the solid network on the scenes of every strategy
//!   (regular, and each way of dropping a hypothesis): rattlers, floppy modes, clusters that
//!   join two walls, and whether every Theorem 5.1 violation is a rattler.
//!
//! `cargo run --release --features proptest --example fuzz_studies -- critical-d`

use granet::fuzz::{critical_d, evaluate};
use granet::strategies::{self, RegularParams};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

fn params(n: usize, seed: u64, jitter: f64) -> RegularParams {
    RegularParams {
        nx: n,
        ny: n,
        radius: 0.5,
        jitter,
        seed,
        d: 1e6,
        walls: [1.0; 4],
    }
}

fn critical() {
    println!(
        "{:>5} {:>6} {:>10} {:>10} {:>10} {:>8}",
        "side", "N", "min d*", "median d*", "max d*", "seconds"
    );
    for n in [3usize, 4, 6, 8, 12, 16, 24, 32] {
        let started = std::time::Instant::now();
        let mut found: Vec<f64> = (0..8)
            .filter_map(|seed| critical_d(&params(n, seed, 0.05).scene(), 1e-4, 1e6))
            .collect();
        found.sort_by(f64::total_cmp);
        let fmt = |x: Option<&f64>| x.map_or("-".to_string(), |v| format!("{v:.3e}"));
        println!(
            "{:>5} {:>6} {:>10} {:>10} {:>10} {:>8.1}",
            n,
            n * n,
            fmt(found.first()),
            fmt(found.get(found.len() / 2)),
            fmt(found.last()),
            started.elapsed().as_secs_f64()
        );
    }
}

fn shear_control() {
    let (mut cases, mut a1, mut fails) = (0, 0, 0);
    for seed in 0..60u64 {
        let n = 3 + (seed as usize % 6);
        let p = params(n, seed, 0.05);
        let mut scene = p.scene();
        let lift = 0.01 * p.radius * (0.1 + 1.9 * ((seed * 7919) % 100) as f64 / 100.0);
        let ratio = 1.2 + 0.5 * ((seed * 104_729) % 100) as f64 / 100.0;
        for g in scene.groups.iter_mut() {
            g.translate = [0.0, 0.0];
        }
        scene.groups[1].translate = [ratio * lift, lift];
        let v = evaluate(&scene);
        cases += 1;
        if v.hypotheses.values().all(|h| *h == Some(true)) {
            a1 += 1;
        }
        if v.theorem == Some(false) {
            fails += 1;
        }
    }
    println!("shear walls, generic scenes: {cases} cases, {a1} satisfy every hypothesis, Theorem 5.1 fails on {fails}");
}

fn clusters() {
    println!(
        "{:<28} {:>5} {:>8} {:>9} {:>9} {:>8} {:>9} {:>9} {:>8}",
        "scenes",
        "cases",
        "theorem",
        "rattlers",
        "⊇ viol.",
        "floppy",
        "differ",
        "spanning",
        "seconds"
    );
    let kinds = [
        "regular",
        "boundary_adjacency",
        "anchored",
        "full_rank",
        "generic_prestress",
        "a3_gaps",
        "delaunay",
    ];
    for kind in kinds {
        let strategy = if kind == "regular" {
            strategies::regular_scenes(8, 1e6..=1e6).boxed()
        } else {
            strategies::dropping(kind, 8, 1e6..=1e6).expect("a strategy")
        };
        let mut runner = TestRunner::deterministic();
        let started = std::time::Instant::now();
        let (mut cases, mut violated, mut with_rattlers, mut covered) = (0, 0, 0, 0);
        let (mut floppy, mut differ, mut spanning) = (0, 0, 0);
        for _ in 0..200 {
            let mut scene = strategy.new_tree(&mut runner).expect("a scene").current();
            scene.outputs.rigid_clusters = true;
            let Ok(report) = granet::run(&scene) else {
                continue;
            };
            let (Some(rc), Some(theorem)) = (&report.rigid_clusters, &report.theorem) else {
                continue;
            };
            cases += 1;
            violated += usize::from(!theorem.violations.is_empty());
            with_rattlers += usize::from(!rc.rattlers.is_empty());
            covered += usize::from(theorem.violations.iter().all(|v| rc.rattlers.contains(v)));
            floppy +=
                usize::from(rc.floppy_modes.generic > 0 || rc.floppy_modes.numerical > Some(0));
            differ += usize::from(
                rc.floppy_modes
                    .numerical
                    .is_some_and(|k| k != rc.floppy_modes.generic),
            );
            spanning += usize::from(rc.clusters.iter().any(|c| c.groups.len() >= 2));
        }
        println!(
            "{kind:<28} {cases:>5} {violated:>8} {with_rattlers:>9} {covered:>9} {floppy:>8} {differ:>9} {spanning:>9} {:>8.1}",
            started.elapsed().as_secs_f64()
        );
    }
}

fn main() {
    match std::env::args().nth(1).as_deref() {
        Some("critical-d") => critical(),
        Some("shear-control") => shear_control(),
        Some("clusters") => clusters(),
        _ => {
            eprintln!("usage: fuzz_studies critical-d | shear-control | clusters");
            std::process::exit(2);
        }
    }
}
