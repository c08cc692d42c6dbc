//! A scene that has passed validation, with what validation derived from it: the contact
//! table, the time step and the neighbour grid's domain. Built once ([`Scene::validated`]) and
//! passed to every code, so nothing downstream re-derives (or re-checks) them.

use super::{Geometry, Scene, SceneError};
use crate::contact::ContactTable;

/// Horizontal extent of the neighbour grid: lower corner and size (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Domain {
    /// Lower corner (x, y) (m).
    pub lo: [f64; 2],
    /// Size (x, y) (m).
    pub extent: [f64; 2],
}

impl Domain {
    /// The square around a circular cell, or the periodic box.
    pub fn of(geometry: &Geometry) -> Domain {
        match *geometry {
            Geometry::Circular { radius } => Domain {
                lo: [-radius, -radius],
                extent: [2.0 * radius, 2.0 * radius],
            },
            Geometry::Periodic { lx, ly } => Domain {
                lo: [0.0, 0.0],
                extent: [lx, ly],
            },
        }
    }
}

/// A validated scene and what validation derived from it. It dereferences to the [`Scene`];
/// it cannot be changed (change the scene and validate again).
#[derive(Debug, Clone, PartialEq)]
pub struct ValidScene {
    scene: Scene,
    table: ContactTable,
    dt: f64,
    domain: Domain,
}

impl ValidScene {
    /// Validates `scene` (every field, see [`Scene::validate`]) and keeps what it derived.
    pub fn new(scene: Scene) -> Result<ValidScene, SceneError> {
        let table = scene.checked_table()?;
        Ok(ValidScene::with_table(scene, table))
    }

    /// `scene` with its contact table derived but its fields not checked: for tests that force
    /// a scene the validation refuses (a time step beyond the stability limit, say) through a
    /// code to check the code's own guards. The error is the contact formulas' (as in
    /// [`Scene::validate`]).
    #[doc(hidden)]
    pub fn unchecked(scene: Scene) -> Result<ValidScene, SceneError> {
        let table = scene.contact_table()?;
        Ok(ValidScene::with_table(scene, table))
    }

    /// A variant of an already valid scene with the same contact table (masses and contact
    /// parameters unchanged, e.g. the quiet scene of an impact test).
    pub(crate) fn with_table(scene: Scene, table: ContactTable) -> ValidScene {
        ValidScene {
            dt: scene.dt(),
            domain: Domain::of(&scene.geometry),
            scene,
            table,
        }
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The scene's contact table (one set of derived parameters per pair kind).
    pub fn table(&self) -> &ContactTable {
        &self.table
    }

    /// The time step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The neighbour grid's domain.
    pub fn domain(&self) -> Domain {
        self.domain
    }

    /// The scene, to change and validate again.
    pub fn into_scene(self) -> Scene {
        self.scene
    }
}

impl std::ops::Deref for ValidScene {
    type Target = Scene;
    fn deref(&self) -> &Scene {
        &self.scene
    }
}

impl Scene {
    /// Validates the scene (see [`Scene::validate`]) into a [`ValidScene`] (a copy).
    pub fn validated(&self) -> Result<ValidScene, SceneError> {
        ValidScene::new(self.clone())
    }
}
