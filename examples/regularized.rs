//! The interior point with a proximal term on the multipliers (`IpmSettings::regularization`,
//! towards zero): its iterations and whether the certified route still verifies, on the hex
//! shear box of the given side (seed 7, jitter 0.05). `docs/performance.md` shows a run.
//!
//! `cargo run --release --example regularized -- 100`

use granet::solver::{self, Settings};
use granet::unstable::solver::normal::Factorizer;
use granet::{Built, Scene};

fn main() -> Result<(), granet::Error> {
    let side = match std::env::args().nth(1).map(|s| s.parse::<usize>()) {
        None => 32,
        Some(Ok(side)) if side >= 3 => side,
        Some(_) => {
            eprintln!("usage: regularized [SIDE >= 3]");
            std::process::exit(2);
        }
    };
    let scene = Scene::shear_box(side, 7, 0.05, 0.0);
    let built = Built::new(&scene)?;
    let problem = built.assemble(&scene);
    println!("hex shear box {side} × {side}, seed 7");
    for rho in [0.0, 1e-10, 1e-8, 1e-6, 1e-4] {
        let mut settings = Settings::from_scene(&scene.solve);
        settings.ipm.regularization = rho;
        let started = std::time::Instant::now();
        let solution = solver::solve(&problem, &settings, None, &mut Factorizer::new(&problem));
        let seconds = started.elapsed().as_secs_f64();
        let (verified, epsilon) = solution
            .certificate
            .as_ref()
            .map_or((false, f64::NAN), |c| (c.verified, c.epsilon));
        println!(
            "ρ = {rho:.0e}: {seconds:.2} s, {} interior-point iterations, verified {verified}, ε {epsilon:.1e}",
            solution.iterations
        );
    }
    Ok(())
}
