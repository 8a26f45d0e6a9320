//! Drives granet as a library, the way a cargo dependency would: build a shear box in code,
//! solve it, and read the contact states and the theorem verdict.
//!
//! `cargo run --release --example shear_box`

use granet::scene::{Generator, GroupSpec, PackingSpec, Side};
use granet::Scene;

fn main() -> Result<(), granet::Error> {
    let (gamma, lift) = (0.02, 0.03);
    let wall = |side, translate| GroupSpec {
        name: Some(format!("{side:?}").to_lowercase()),
        side: Some(side),
        translate,
        ..GroupSpec::default()
    };
    let scene = Scene {
        name: Some("library-shear-box".into()),
        packing: PackingSpec {
            particles: None,
            generator: Some(Generator::Hex {
                nx: 24,
                ny: 24,
                radius: 0.5,
                jitter: 0.05,
                seed: 7,
                polydispersity: 0.0,
            }),
        },
        groups: vec![
            wall(Side::Bottom, [0.0, 0.0]),
            wall(Side::Top, [gamma, lift]),
            wall(Side::Left, [gamma / 2.0, lift / 2.0]),
            wall(Side::Right, [gamma / 2.0, lift / 2.0]),
        ],
        ..Scene::default_scene()
    };
    scene.validate()?;
    let outcome = granet::run_detailed(&scene)?;
    let report = &outcome.report;
    print!("{}", report.summary());
    let contacts = report.contacts.as_ref().expect("contacts were asked for");
    let strongest = contacts
        .iter()
        .max_by(|a, b| a.reaction.total_cmp(&b.reaction))
        .expect("the packing has contacts");
    println!(
        "strongest force-chain link: ({}, {}) with reaction {:.3e}",
        strongest.i, strongest.j, strongest.reaction
    );
    Ok(())
}
