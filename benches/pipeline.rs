//! Build, assembly and solve (certified, and the interior point alone) of hex shear boxes at N = 10³, 10⁴ (and 10⁵ with
//! `GRANET_BENCH_LARGE=1`), and the reduced against the lifted form of the QP.
//!
//! `cargo bench --bench pipeline` (all), `cargo bench --bench pipeline -- form` (the forms).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use granet::scene::QpForm;
use granet::{Built, Scene};

/// The default shear box with `side × side` particles at solver tolerance 1e-8.
fn shear_box(side: usize) -> Scene {
    let mut scene = Scene::default_scene();
    if let Some(granet::scene::Generator::Hex { nx, ny, .. }) = &mut scene.packing.generator {
        *nx = side;
        *ny = side;
    }
    scene.solve.tolerance = 1e-8;
    scene.outputs.order_parameter.clear();
    scene
}

fn sides() -> Vec<usize> {
    let mut s = vec![32, 100];
    if std::env::var_os("GRANET_BENCH_LARGE").is_some() {
        s.push(316);
    }
    s
}

fn stages(c: &mut Criterion) {
    let mut group = c.benchmark_group("stages");
    group.sample_size(10);
    for side in sides() {
        let n = side * side;
        let scene = shear_box(side);
        group.bench_with_input(BenchmarkId::new("build", n), &scene, |b, s| {
            b.iter(|| Built::new(s).unwrap())
        });
        let built = Built::new(&scene).unwrap();
        group.bench_with_input(BenchmarkId::new("assemble", n), &scene, |b, s| {
            b.iter(|| built.assemble(s))
        });
        let problem = built.assemble(&scene);
        for (name, method) in [
            ("solve.exact", granet::solver::SolveMethod::Certified),
            ("solve.ipm", granet::solver::SolveMethod::Auto),
        ] {
            let mut settings = granet::solver::Settings::from_scene(&scene.solve);
            settings.method = method;
            group.bench_with_input(BenchmarkId::new(name, n), &settings, |b, s| {
                b.iter(|| {
                    let mut factorizer =
                        granet::unstable::solver::normal::Factorizer::new(&problem);
                    granet::solver::solve(&problem, s, None, &mut factorizer)
                })
            });
        }
        group.bench_with_input(BenchmarkId::new("run", n), &scene, |b, s| {
            b.iter(|| granet::run(s).unwrap())
        });
    }
    group.finish();
}

fn forms(c: &mut Criterion) {
    let mut group = c.benchmark_group("form");
    group.sample_size(10);
    for side in [32, 100] {
        let n = side * side;
        let scene = shear_box(side);
        let built = Built::new(&scene).unwrap();
        let problem = built.assemble(&scene);
        for (name, form) in [("lifted", QpForm::Lifted), ("reduced", QpForm::Reduced)] {
            let mut settings = granet::solver::Settings::from_scene(&scene.solve);
            settings.form = form;
            group.bench_with_input(BenchmarkId::new(name, n), &settings, |b, s| {
                b.iter(|| granet::unstable::solver::clarabel::solve(&problem, s))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, stages, forms);
criterion_main!(benches);
