//! Presets load, validate and place their spheres; bad scenes are refused naming the field.

use bilayer::scene::{placement, presets};

#[test]
fn every_preset_loads_and_places_without_overlap() {
    for name in presets::NAMES {
        let scene = presets::load(name).unwrap();
        let p = placement::place(&scene, 0);
        assert_eq!(p.positions.len(), scene.lower_count() + 1, "{name}");
        let r = scene.species.lower.radius();
        for i in 0..p.n_lower {
            for j in 0..i {
                let (a, b) = (p.positions[i], p.positions[j]);
                let (dx, dy) = placement::horizontal_separation(&scene, a[0] - b[0], a[1] - b[1]);
                let d = (dx * dx + dy * dy + (a[2] - b[2]).powi(2)).sqrt();
                assert!(
                    d >= 2.0 * r * (1.0 - 1e-9),
                    "{name}: spheres {i},{j} overlap, d = {d}"
                );
            }
        }
    }
}
