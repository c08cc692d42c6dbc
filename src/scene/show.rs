//! The self-documenting TOML of `bilayer scene show`: every field of a [`Scene`], defaulted
//! ones included, each preceded by a comment with its meaning, unit and default. The text
//! parses back to the same scene (same [`Scene::hash_hex`]): a field whose absence means
//! something a value cannot say (`contact.max_overlap_ratio`, the unused one of
//! `time.steps_per_collision` and `time.dt`) is printed commented out.

use super::Scene;
use toml::Value;

/// One documented field: its key within its section, what it means (with its unit) and what
/// an omitted field means.
struct Field {
    key: &'static str,
    doc: &'static str,
    default: Omitted,
}

/// What omitting a field means.
enum Omitted {
    /// The field must be given.
    Required,
    /// Omitted means this value (TOML text).
    Value(&'static str),
    /// Optional, and omitting it means something no value says (the second text); printed
    /// commented out with the first text as an example value.
    Absent(&'static str, &'static str),
}

/// One `[section]` (or the top level, `path` empty) and its fields in file order.
struct Section {
    path: &'static str,
    doc: &'static str,
    fields: &'static [Field],
}

use self::Omitted::{Absent, Required, Value as Def};

/// The fields of either species.
const SPECIES: &[Field] = &[
    Field {
        key: "diameter",
        doc: "Diameter d (m).",
        default: Required,
    },
    Field {
        key: "density",
        doc: "Mass density rho (kg/m^3); mass m = rho pi d^3 / 6.",
        default: Required,
    },
];

/// Every field of a scene, in the order a scene file lists them.
const SECTIONS: &[Section] = &[
    Section {
        path: "",
        doc: "",
        fields: &[
            Field {
                key: "name",
                doc: "Short name used in file and directory names: 1 to 64 characters from \
                      A-Z a-z 0-9 _ -, the first a letter or digit.",
                default: Required,
            },
            Field {
                key: "description",
                doc: "One line saying what the case is (at most 200 characters).",
                default: Def("\"\""),
            },
            Field {
                key: "seed",
                doc: "Base seed of the portable RNG (ChaCha8) of the initial placement; run k of \
                      an ensemble uses stream k of this seed (`--seed` overrides it).",
                default: Required,
            },
            Field {
                key: "gravity",
                doc: "Gravitational acceleration g along -z (m/s^2).",
                default: Required,
            },
        ],
    },
    Section {
        path: "geometry",
        doc: "The cell's horizontal boundary; the plate is the plane z = z_p(t). kind = \
              \"circular\" (radius) or \"periodic\" (lx, ly).",
        fields: &[
            Field {
                key: "kind",
                doc: "\"circular\": a cylindrical side wall centred on the origin, moving with \
                      the plate; \"periodic\": a box [0, lx) x [0, ly) periodic in x and y, no \
                      side wall. Open top either way.",
                default: Required,
            },
            Field {
                key: "radius",
                doc: "Circular cells: inner radius R of the side wall (m).",
                default: Required,
            },
            Field {
                key: "side_faces",
                doc: "Circular cells: the side wall as this many flat faces tangent to the circle \
                      of radius R (at least 8), as YADE builds it; left out, an exact cylinder. \
                      Native and YADE; LIGGGHTS refuses it.",
                default: Absent("128", "an exact cylinder"),
            },
            Field {
                key: "lx",
                doc: "Periodic boxes: period along x (m).",
                default: Required,
            },
            Field {
                key: "ly",
                doc: "Periodic boxes: period along y (m).",
                default: Required,
            },
        ],
    },
    Section {
        path: "drive",
        doc: "Sinusoidal plate motion z_p(t) = A sin(2 pi f t + phase).",
        fields: &[
            Field {
                key: "frequency",
                doc: "Shaking frequency f (Hz).",
                default: Required,
            },
            Field {
                key: "gamma_rms",
                doc: "rms acceleration Gamma_rms = A_rms (2 pi f)^2 / g (dimensionless); the peak \
                      amplitude is A = sqrt(2) A_rms (m).",
                default: Required,
            },
            Field {
                key: "phase",
                doc: "Phase of the plate at t = 0 (rad).",
                default: Def("0.0"),
            },
            Field {
                key: "frame",
                doc: "Frame the equations of motion are integrated in: \"lab\" (plate, wall and \
                      floor move) or \"plate\" (they are static and gravity is modulated, \
                      g_eff(t) = g - A w^2 sin(w t + phase); z and vz are then plate-relative).",
                default: Def("\"lab\""),
            },
        ],
    },
    Section {
        path: "species.lower",
        doc: "The spheres of the lower layer (steel in the paper).",
        fields: SPECIES,
    },
    Section {
        path: "species.tracer",
        doc: "The single upper-layer tracer (Delrin in the paper).",
        fields: SPECIES,
    },
    Section {
        path: "lower_layer",
        doc: "How the lower layer starts and whether it moves.",
        fields: &[
            Field {
                key: "frozen",
                doc: "A frozen layer moves rigidly with the plate and is never integrated.",
                default: Def("false"),
            },
            Field {
                key: "arrangement",
                doc: "Initial arrangement: { kind = \"random\", count = N } places N spheres at \
                      random without overlap (stacked as needed, then settled by the settle \
                      phase); { kind = \"hexagonal\", nx, ny, spacing } is an nx x ny lattice \
                      resting on the plate, rows along x, centre distance spacing (m) within a \
                      row, ny even in a periodic box, which must hold the lattice exactly.",
                default: Required,
            },
            Field {
                key: "body",
                doc: "How the lower spheres are joined: { kind = \"rigid_dimer\", separation = \
                      s } makes spheres 2k and 2k + 1 a rigid dimer whose centres stay s (m) \
                      apart, d <= s <= 2 d (the experiment's dimers: d to d + 1.6 mm; \
                      docs/dimers.md; native, LIGGGHTS fix rigid, YADE clumps); { kind = \
                      \"loose_dimer\", play, stop_restitution } keeps them free spheres whose \
                      centres a one-sided tether stops at d + play (m), the stop lasting t_c with \
                      restitution stop_restitution in (0, 1] (native only). Either needs a \
                      random, mobile layer of an even count in a circular cell, velocity_verlet \
                      and stepped free flight.",
                default: Absent(
                    "{ kind = \"rigid_dimer\", separation = 0.004 }",
                    "every lower sphere a body of its own",
                ),
            },
        ],
    },
    Section {
        path: "contact",
        doc: "Linear spring-dashpot contacts with Coulomb friction; k_n and gamma_n are \
              derived per pair from e and t_c (`bilayer scene check` prints them). Each pair kind is \
              { restitution = e, friction = mu }: normal coefficient of restitution e in \
              (0, 1] and Coulomb friction coefficient mu >= 0, |F_t| <= mu |F_n| \
              (both dimensionless).",
        fields: &[
            Field {
                key: "normal_force",
                doc: "\"clipped\": F_n = max(0, k_n delta + gamma_n d(delta)/dt), the contact \
                      ends when the force vanishes; \"attractive\": the textbook force, which \
                      may become negative at the end of a contact.",
                default: Required,
            },
            Field {
                key: "collision_time",
                doc: "Duration t_c of a binary collision, the same for every pair; fixes the \
                      stiffness (s).",
                default: Required,
            },
            Field {
                key: "tangential_stiffness_ratio",
                doc: "k_t / k_n (dimensionless).",
                default: Required,
            },
            Field {
                key: "tangential_damping_ratio",
                doc: "gamma_t / gamma_n (dimensionless).",
                default: Required,
            },
            Field {
                key: "coulomb_test",
                doc: "What the Coulomb test compares with mu |F_n|: \"elastic_part\" (the shear \
                      spring alone, as LIGGGHTS 3.8 and YADE do) or \"total_force\" (spring \
                      plus dashpot, strict Coulomb; native engine only).",
                default: Def("\"elastic_part\""),
            },
            Field {
                key: "tangential_law",
                doc: "The tangential force law: \"spring_history\" (spring k_t with history plus \
                      dashpot, Coulomb-capped as coulomb_test says), \"viscous_coulomb\" (F_t = \
                      -min(gamma_t |v_t|, mu |F_n|) v_t / |v_t|, no spring; YADE cannot express \
                      it) or \"sliding\" (F_t = -mu |F_n| v_t / |v_t| regularised by the step; \
                      native engine only).",
                default: Def("\"spring_history\""),
            },
            Field {
                key: "rotation",
                doc: "Whether the spheres rotate. false: every angular velocity stays zero \
                      (torques are not integrated, as for an infinite moment of inertia), the \
                      tangential force still acts on the centre of mass, and a contact's \
                      tangential effective mass is m_eff instead of 2/7 m_eff (LIGGGHTS fix nve \
                      instead of nve/sphere; YADE blockedDOFs \"XYZ\").",
                default: Def("true"),
            },
            Field {
                key: "max_overlap_ratio",
                doc: "Largest overlap a native run may reach, as a fraction of the smaller \
                      radius of the touching pair (dimensionless; a wall counts as infinitely \
                      large). A run beyond it is an error; a value above the default, below \
                      0.5, is the explicit opt-in to softer springs.",
                default: Absent("0.02", "the limit is 0.02"),
            },
            Field {
                key: "lower_lower",
                doc: "Lower sphere with lower sphere.",
                default: Required,
            },
            Field {
                key: "lower_tracer",
                doc: "Lower sphere with the tracer.",
                default: Required,
            },
            Field {
                key: "lower_plate",
                doc: "Lower sphere with the plate.",
                default: Required,
            },
            Field {
                key: "tracer_plate",
                doc: "Tracer with the plate.",
                default: Required,
            },
            Field {
                key: "lower_wall",
                doc: "Lower sphere with the side wall (circular cells).",
                default: Required,
            },
            Field {
                key: "tracer_wall",
                doc: "Tracer with the side wall (circular cells).",
                default: Required,
            },
            Field {
                key: "tracer_floor",
                doc: "Tracer with the virtual floor.",
                default: Required,
            },
        ],
    },
    Section {
        path: "virtual_floor",
        doc: "The tracer-only plane that stands for the paper's dimers' connecting rods.",
        fields: &[
            Field {
                key: "enabled",
                doc: "Whether the floor exists.",
                default: Required,
            },
            Field {
                key: "height_factor",
                doc: "The tracer touches the floor when its centre is less than height_factor \
                      d_tracer above the plate: the plane is at z_p + (height_factor - 1/2) \
                      d_tracer (dimensionless; paper: 0.93).",
                default: Required,
            },
        ],
    },
    Section {
        path: "time",
        doc: "Time step and run phases. Exactly one of steps_per_collision and dt is given.",
        fields: &[
            Field {
                key: "steps_per_collision",
                doc: "Time step as a fraction of the collision time, dt = t_c / \
                      steps_per_collision (dimensionless).",
                default: Absent("25.0", "dt is given instead"),
            },
            Field {
                key: "dt",
                doc: "Absolute time step (s).",
                default: Absent("1e-6", "dt = collision_time / steps_per_collision"),
            },
            Field {
                key: "integrator",
                doc: "The native engine's scheme: \"velocity_verlet\" (kick-drift-kick, the \
                      force at the step, as LIGGGHTS and YADE), \"onset_resolved\" \
                      (discrete-exact coefficients, contact ends resolved within the step) or \
                      \"velocity_verlet_matched\" (velocity Verlet with discrete-exact \
                      coefficients: no O(dt) dashpot lag).",
                default: Def("\"velocity_verlet\""),
            },
            Field {
                key: "free_flight",
                doc: "How the native engine advances a sphere that touches nothing (lab frame \
                      only): \"stepped\" (every sphere at every step, plain velocity Verlet), \
                      \"closed_form\" (x + v t + g t^2/2 until the sphere could touch \
                      something; only rounding differs from stepped) or \
                      \"closed_form_checked\" (closed_form, with every sleeping sphere also \
                      checked for contact at every step; slow, for tests).",
                default: Absent(
                    "\"stepped\"",
                    "\"closed_form\" in the lab frame, \"stepped\" in the plate frame and \
                     with lower_layer.body (until 2026-12-22 \"stepped\" everywhere)",
                ),
            },
            Field {
                key: "settle",
                doc: "Settling time with the plate shaking, not recorded (s).",
                default: Required,
            },
            Field {
                key: "transient",
                doc: "Further unrecorded time to forget the initial state (s).",
                default: Required,
            },
            Field {
                key: "sample",
                doc: "Recorded time (s); `bilayer run --duration` overrides it.",
                default: Required,
            },
        ],
    },
    Section {
        path: "sampling",
        doc: "The camera.",
        fields: &[
            Field {
                key: "fps",
                doc: "Camera frame rate (1/s); frames are round(1 / (fps dt)) steps apart.",
                default: Required,
            },
            Field {
                key: "radial_cuts",
                doc: "Radial cuts r/R (dimensionless): statistics of the samples whose centre \
                      lies within r of the cell centre (circular cells; the full cell is \
                      always reported too).",
                default: Required,
            },
            Field {
                key: "pdf_bin_width",
                doc: "Width of the velocity histogram bins (m/s); pdfs are rebinned in v/sigma \
                      on output.",
                default: Required,
            },
        ],
    },
];

/// Wraps `text` into `# ` comment lines of at most ~96 characters.
fn comment(out: &mut String, text: &str) {
    let mut line = String::from("#");
    for word in text.split_whitespace() {
        if line.len() + 1 + word.len() > 96 && line.len() > 1 {
            out.push_str(&line);
            out.push('\n');
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
}

/// A value as TOML text; tables inline with `kind` first.
fn value_text(value: &Value) -> String {
    match value {
        Value::Table(table) => {
            let mut keys: Vec<&String> = table.keys().collect();
            keys.sort_by_key(|k| (k.as_str() != "kind", table_order(k)));
            let cells: Vec<String> = keys
                .iter()
                .map(|k| format!("{k} = {}", value_text(&table[k.as_str()])))
                .collect();
            format!("{{ {} }}", cells.join(", "))
        }
        Value::Array(items) => {
            let cells: Vec<String> = items.iter().map(value_text).collect();
            format!("[{}]", cells.join(", "))
        }
        other => other.to_string(),
    }
}

/// Order of the keys of inline tables: the model's field order.
fn table_order(key: &str) -> usize {
    ["restitution", "friction", "count", "nx", "ny", "spacing"]
        .iter()
        .position(|k| *k == key)
        .unwrap_or(usize::MAX)
}

/// The scene's canonical TOML as a table.
fn canonical_table(scene: &Scene) -> toml::Table {
    toml::from_str(&scene.to_toml_string()).expect("the canonical TOML of a Scene parses")
}

/// The table at a dotted path of `root` ("" is `root` itself).
fn table_at<'a>(root: &'a toml::Table, path: &str) -> Option<&'a toml::Table> {
    let mut table = root;
    for part in path.split('.').filter(|p| !p.is_empty()) {
        table = table.get(part)?.as_table()?;
    }
    Some(table)
}

impl Scene {
    /// The scene as self-documenting TOML (what `bilayer scene show` prints): every field,
    /// defaulted ones included, under a comment giving its meaning, unit and default. Parses
    /// back to an identical scene.
    pub fn documented_toml(&self) -> String {
        let mut root = canonical_table(self);
        // Defaults the canonical TOML leaves out so old scene files keep their hash; stating
        // them here changes nothing the file means.
        // (A law without a spring refuses any coulomb_test, the default spelled out included.)
        if let Some(contact) = root.get_mut("contact").and_then(Value::as_table_mut) {
            if self.contact.tangential_law.is_default() {
                contact
                    .entry("coulomb_test")
                    .or_insert_with(|| Value::String("elastic_part".into()));
            }
            contact
                .entry("tangential_law")
                .or_insert_with(|| Value::String("spring_history".into()));
            contact
                .entry("rotation")
                .or_insert(Value::Boolean(super::DEFAULT_ROTATION));
        }
        let mut out = String::new();
        comment(
            &mut out,
            &format!(
                "Scene {:?} as bilayer reads it. Every field is listed with its meaning, unit \
                 and what an omitted field means; a commented-out field is absent. All \
                 quantities SI. docs/scenes.md says which values the paper gives and which \
                 are ours.",
                self.name
            ),
        );
        for section in SECTIONS {
            let Some(table) = table_at(&root, section.path) else {
                continue;
            };
            if !section.path.is_empty() {
                out.push('\n');
                comment(&mut out, section.doc);
                out.push_str(&format!("[{}]\n", section.path));
            }
            for field in section.fields {
                let value = table.get(field.key);
                match (&field.default, value) {
                    (Required, None) => continue, // the other variant of a tagged enum
                    (Required, Some(_)) => comment(&mut out, &format!("{} Required.", field.doc)),
                    (Def(d), _) => comment(&mut out, &format!("{} Default: {d}.", field.doc)),
                    (Absent(_, meaning), Some(_)) => comment(
                        &mut out,
                        &format!("{} Optional; omitted: {meaning}.", field.doc),
                    ),
                    (Absent(_, meaning), None) => comment(
                        &mut out,
                        &format!("{} Optional; omitted (as here): {meaning}.", field.doc),
                    ),
                }
                match (value, &field.default) {
                    (Some(v), _) => out.push_str(&format!("{} = {}\n", field.key, value_text(v))),
                    (None, Absent(example, _)) => {
                        out.push_str(&format!("# {} = {example}\n", field.key))
                    }
                    // A defaulted field the scene file leaves out (written only when set).
                    (None, Def(d)) => out.push_str(&format!("{} = {d}\n", field.key)),
                    (None, _) => {}
                }
            }
        }
        out
    }

    /// Dotted paths of the fields of this scene's canonical TOML that the documented TOML has
    /// no comment for (empty when [`Scene::documented_toml`] covers every field).
    pub fn undocumented_fields(&self) -> Vec<String> {
        let root = canonical_table(self);
        let mut missing = Vec::new();
        let mut walk = |path: String, table: &toml::Table| {
            for key in table.keys() {
                let full = if path.is_empty() {
                    key.clone()
                } else {
                    format!("{path}.{key}")
                };
                let documented = SECTIONS.iter().any(|s| {
                    s.path == path && s.fields.iter().any(|f| f.key == key) || s.path == full
                });
                if !documented {
                    missing.push(full);
                }
            }
        };
        walk(String::new(), &root);
        for section in SECTIONS.iter().filter(|s| !s.path.is_empty()) {
            if let Some(t) = table_at(&root, section.path) {
                walk(section.path.to_string(), t);
            }
        }
        missing.retain(|p| p != "species");
        missing
    }
}
