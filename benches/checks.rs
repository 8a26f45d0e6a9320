//! The hypothesis checks on jittered hex packings: every linear-time check together, the
//! costlier of them on their own, the exact cell-connectivity search and the (2,3) pebble game.
//! (`full_rank`'s sparse Cholesky factorization and A1's solves are measured with the pipeline.)
//!
//! `cargo bench --features cli --bench checks` measures N = 1e4 and 1e5;
//! `GRANET_BENCH_LARGE=1 cargo bench --features cli --bench checks` adds N = 1e6.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode};
use granet::unstable::checks::planar::{self, Embedding};
use granet::unstable::checks::{geometry, no_new_contacts, regular, rigidity};
use granet::{Built, Scene};
use nalgebra::Vector2;

/// A jittered `side × side` hex packing with four walls.
fn hex(side: usize) -> (Scene, Built) {
    let scene = Scene::from_toml_str(&format!(
        r#"
        [packing]
        generator = {{ kind = "hex", nx = {side}, ny = {side}, radius = 0.5, jitter = 0.05, seed = 0 }}
        [[groups]]
        side = "bottom"
        [[groups]]
        side = "top"
        translate = [0.0, 0.01]
        [[groups]]
        side = "left"
        [[groups]]
        side = "right"
        "#
    ))
    .expect("valid scene");
    let built = Built::new(&scene).expect("builds");
    (scene, built)
}

/// Every linear-time check: `triangulation`, `delaunay`, `sequential_triangles`,
/// `boundary_adjacency`, `anchored`, `a3_gaps`, `generic_prestress`, and `no_new_contacts`.
fn linear(built: &Built, still: &[Vector2<f64>]) -> usize {
    let emb = Embedding::new(&built.packing.centres, &built.graph);
    let checks = [
        planar::triangulation(built, &emb),
        planar::delaunay(built, &emb, 1e-6),
        regular::sequential_triangles(built, &emb),
        regular::boundary_adjacency(built),
        regular::anchored(built),
        geometry::a3_gaps(built),
        geometry::generic_prestress(built),
        no_new_contacts(built, still),
    ];
    checks.iter().filter(|c| c.holds == Some(true)).count()
}

fn sides() -> Vec<usize> {
    let mut s = vec![100, 316];
    if std::env::var_os("GRANET_BENCH_LARGE").is_some() {
        s.push(1000);
    }
    s
}

fn bench_checks(c: &mut Criterion) {
    let mut group = c.benchmark_group("checks");
    group.sampling_mode(SamplingMode::Flat).sample_size(10);
    for side in sides() {
        let (_, built) = hex(side);
        let n = built.packing.len();
        let still = vec![Vector2::zeros(); n];
        group.bench_with_input(BenchmarkId::new("linear", n), &built, |b, built| {
            b.iter(|| black_box(linear(built, &still)))
        });
        group.bench_with_input(BenchmarkId::new("embedding", n), &built, |b, built| {
            b.iter(|| black_box(Embedding::new(&built.packing.centres, &built.graph)))
        });
        let emb = Embedding::new(&built.packing.centres, &built.graph);
        group.bench_with_input(BenchmarkId::new("delaunay", n), &built, |b, built| {
            b.iter(|| black_box(planar::delaunay(built, &emb, 1e-6)))
        });
        group.bench_with_input(BenchmarkId::new("anchored", n), &built, |b, built| {
            b.iter(|| black_box(regular::anchored(built)))
        });
        group.bench_with_input(
            BenchmarkId::new("no_new_contacts", n),
            &built,
            |b, built| b.iter(|| black_box(no_new_contacts(built, &still))),
        );
        group.bench_with_input(BenchmarkId::new("cell_connected", n), &built, |b, built| {
            b.iter(|| black_box(regular::cell_connected(built, &emb, usize::MAX)))
        });
        group.bench_with_input(BenchmarkId::new("pebble_game", n), &built, |b, built| {
            b.iter(|| black_box(rigidity::pebble_game(built)))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_checks);
criterion_main!(benches);
