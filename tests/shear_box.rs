//! The shear-box builder is the one definition of the default scene's walls and packing.

use granet::scene::{Generator, ShearBox};
use granet::{Built, Scene};

#[test]
fn the_default_scene_is_the_default_shear_box() {
    let scene = Scene::default_scene();
    let shear_box = ShearBox::default();
    assert_eq!(scene.packing, shear_box.packing());
    assert_eq!(scene.groups, shear_box.groups());
}

#[test]
fn shear_box_scenes_move_the_walls_as_documented() {
    let shear_box = ShearBox {
        nx: 7,
        ny: 5,
        shear: 0.02,
        lift: 0.03,
        polydispersity: 0.1,
        seed: 9,
        ..ShearBox::default()
    };
    let groups = shear_box.groups();
    let names: Vec<_> = groups.iter().map(|g| g.name.clone().unwrap()).collect();
    assert_eq!(names, ["bottom", "top", "left", "right"]);
    assert_eq!(groups[0].translate, [0.0, 0.0]);
    assert_eq!(groups[1].translate, [0.02, 0.03]);
    assert_eq!(groups[2].translate, [0.01, 0.015]);
    assert_eq!(groups[3].translate, groups[2].translate);
    let Some(Generator::Hex { nx, ny, seed, .. }) = shear_box.packing().generator else {
        panic!("a hex generator");
    };
    assert_eq!((nx, ny, seed), (7, 5, 9));
    let scene = Scene {
        packing: shear_box.packing(),
        groups,
        ..Scene::default_scene()
    };
    let built = Built::new(&scene).unwrap();
    assert_eq!(built.packing.len(), 35);
    assert_eq!(
        Scene::shear_box(12, 3, 0.1, 0.0).groups,
        ShearBox::default().groups()
    );
}
