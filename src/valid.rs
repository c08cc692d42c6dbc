//! A scene that has passed validation, with what validation derived from it: the contact
//! table, the time step and the neighbour grid's domain. Built once ([`Scene::validated`]) and
//! passed to every code, so nothing downstream re-derives (or re-checks) them.
//!
//! It sits after [`crate::scene`] (the fields, checked one by one) and [`crate::contact`] (the
//! table derived from them) in the pipeline: the checks that need the table (the contact
//! formulas' limits, the time step's stability) are made here.

use crate::contact::{ContactTable, PairKind};
use crate::impact::setup::ImpactSetup;
use crate::scene::{invalid, Geometry, Integrator, Scene, SceneError};
use std::path::Path;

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
            Geometry::Circular { radius, .. } => Domain {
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

/// The largest scene file bilayer reads (bytes), defined with the scene's other bounds.
pub use crate::scene::MAX_SCENE_BYTES;

impl ValidScene {
    /// Validates `scene` (every field, see [`Scene::validate`]) and keeps what it derived.
    pub fn new(scene: Scene) -> Result<ValidScene, SceneError> {
        let table = scene.check_fields(contact_table, check_time_step)?;
        Ok(ValidScene::with_table(scene, table))
    }

    /// `scene` with its contact table derived but its fields not checked: for tests that force
    /// a scene the validation refuses (a time step beyond the stability limit, say) through a
    /// code to check the code's own guards. The error is the contact formulas' (as in
    /// [`Scene::validate`]).
    #[doc(hidden)]
    pub fn unchecked(scene: Scene) -> Result<ValidScene, SceneError> {
        let table = contact_table(&scene)?;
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

    /// The impact of pair `kind` of `scene` at the given speeds and the scene's dt.
    pub fn impact_setup(
        &self,
        kind: PairKind,
        normal_speed: f64,
        tangential_speed: f64,
    ) -> ImpactSetup {
        let scene = self;
        let table = scene.table();
        let (lower, tracer) = (&scene.species.lower, &scene.species.tracer);
        let (s1, s2) = match kind {
            PairKind::LowerLower => (lower, Some(lower)),
            PairKind::LowerTracer => (tracer, Some(lower)),
            PairKind::LowerPlate | PairKind::LowerWall => (lower, None),
            PairKind::TracerPlate | PairKind::TracerWall | PairKind::TracerFloor => (tracer, None),
        };
        ImpactSetup {
            kind,
            params: *table.get(kind),
            setting: table.setting,
            tangential_law: scene.contact.tangential_law,
            rotation: scene.contact.rotation,
            radius1: s1.radius(),
            mass1: s1.mass(),
            radius2: s2.map(|s| s.radius()),
            // A frozen lower sphere is kinematic: infinitely heavy, like a wall.
            mass2: match s2 {
                Some(s) if !(kind == PairKind::LowerTracer && scene.lower_layer.frozen) => s.mass(),
                _ => f64::INFINITY,
            },
            normal_speed,
            tangential_speed,
            dt: scene.dt(),
        }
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

impl ValidScene {
    /// Parses and validates a scene from TOML text. `origin` names the source in messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<ValidScene, SceneError> {
        ValidScene::new(Scene::parse_toml(text, origin)?)
    }

    /// Reads and validates a scene file (a regular file of at most [`MAX_SCENE_BYTES`]).
    pub fn from_file(path: &Path) -> Result<ValidScene, SceneError> {
        let text = crate::files::read_text_bounded(path, MAX_SCENE_BYTES, "a scene file").map_err(
            |e| SceneError::Io {
                path: path.display().to_string(),
                message: e.to_string(),
            },
        )?;
        ValidScene::from_toml_str(&text, &path.display().to_string())
    }

    /// Resolves a command-line scene argument, a preset name or a path to a TOML file, and
    /// validates it.
    pub fn load(name_or_path: &str) -> Result<ValidScene, SceneError> {
        if let Some(text) = crate::scene::presets::text(name_or_path) {
            return ValidScene::from_toml_str(text, &format!("preset {name_or_path}"));
        }
        let path = Path::new(name_or_path);
        if path.exists() {
            return ValidScene::from_file(path);
        }
        Err(SceneError::UnknownScene {
            name: name_or_path.to_string(),
            presets: crate::scene::presets::all_names()
                .map(str::to_string)
                .collect(),
        })
    }
}

/// The validating constructors of [`Scene`]: they live here, after the contact table they
/// need, so that the scene module does not import the stages after it.
impl Scene {
    /// Checks every field (the first problem found is returned), including the limits the
    /// derived contact table sets (stability of the time step).
    pub fn validate(&self) -> Result<(), SceneError> {
        self.validated().map(drop)
    }

    /// Validates the scene into a [`ValidScene`] (a copy).
    pub fn validated(&self) -> Result<ValidScene, SceneError> {
        ValidScene::new(self.clone())
    }
}

/// The contact table derived from the scene; an error names the field at fault.
fn contact_table(scene: &Scene) -> Result<ContactTable, SceneError> {
    ContactTable::from_scene(scene).map_err(|(field, e)| invalid(&field, e.to_string()))
}

/// Refuses a time step beyond the velocity-Verlet stability limit or (for the at-step dashpot)
/// the dashpot limit of the table's stiffest pair, naming the field that set dt.
fn check_time_step(scene: &Scene, table: &ContactTable) -> Result<(), SceneError> {
    let t = &scene.time;
    let dt = scene.dt();
    let (stable, stable_kind) = table.stability_limit();
    // The at-step dashpot also needs dt below m_eff / gamma (ContactTable::dashpot_limit).
    let (damped, damped_kind) = match t.integrator {
        Integrator::VelocityVerlet => table.dashpot_limit(),
        // Matched coefficients give gamma_d = m (1 - exp(-2 beta dt)) / dt < m / dt.
        Integrator::OnsetResolved | Integrator::VelocityVerletMatched => {
            (f64::INFINITY, stable_kind)
        }
    };
    if dt > stable.min(damped) {
        let field = if t.dt.is_some() {
            "time.dt"
        } else {
            "time.steps_per_collision"
        };
        let limit = stable.min(damped);
        let why = if dt > stable {
            format!(
                "the velocity-Verlet stability limit {stable:.4e} s of the {} contact \
                         (2 (sqrt(1 + zeta^2) - zeta) / w0)",
                stable_kind.field()
            )
        } else {
            format!(
                "the dashpot limit m_eff / gamma = {damped:.4e} s of the {} contact (one \
                         velocity-Verlet kick of a stronger dashpot reverses the approach speed, \
                         a spurious rebound; a restitution near 0 needs it; integrator = \
                         \"velocity_verlet_matched\" or \"onset_resolved\" does not)",
                damped_kind.field()
            )
        };
        return Err(invalid(
            field,
            format!(
                "dt = {dt:.4e} s exceeds {why}; the largest allowed dt is {limit:.4e} s, \
                     i.e. steps_per_collision >= {:.3}",
                scene.contact.collision_time / limit
            ),
        ));
    }
    Ok(())
}
