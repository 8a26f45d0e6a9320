//! Studies behind docs/FINDINGS.md that a campaign alone does not give.
//!
//! - `critical-d`: the smallest d (in spacings) at which the conclusion (Theorem 5.1 and the ρ
//!   bound) holds on regular scenes, by lattice size, 8 seeds each;
//! - `shear-control`: the walls of `granet fuzz --drop generic_prestress` (only the top wall
//!   moves, sheared by 1.2..1.7 times its lift) on generic scenes (jitter, random δ), to tell
//!   the effect of the non-generic pre-stress from that of the walls.
//!
//! `cargo run --release --features proptest --example fuzz_studies -- critical-d`

use granet::fuzz::{critical_d, evaluate};
use granet::strategies::RegularParams;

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

fn main() {
    match std::env::args().nth(1).as_deref() {
        Some("critical-d") => critical(),
        Some("shear-control") => shear_control(),
        _ => {
            eprintln!("usage: fuzz_studies critical-d | shear-control");
            std::process::exit(2);
        }
    }
}
