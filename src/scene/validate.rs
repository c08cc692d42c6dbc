//! Scene validation: every refusal names the field and says what to do.

use super::{Arrangement, Geometry, LowerBody, PairKind, Scene, MIN_SIDE_FACES};

/// Why a scene cannot be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read scene file {path}: {message}")]
    /// The file could not be read.
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    #[error("{origin}: {message}")]
    /// The TOML is malformed or has unknown or missing keys.
    Parse {
        /// File or preset name.
        origin: String,
        /// The parser's message, with line and column.
        message: String,
    },
    #[error(
        "no preset or file named '{name}'; presets are: {}; or give the path of a TOML scene \
         file (`bilayer scene show s46 > my.toml` writes one to start from)",
        presets.join(", ")
    )]
    /// Neither a preset nor an existing file.
    UnknownScene {
        /// What was asked for.
        name: String,
        /// The presets that exist.
        presets: Vec<String>,
    },
    #[error("scene field `{field}`: {message}")]
    /// A field's value is impossible or unsupported.
    Invalid {
        /// The field's path, e.g. `contact.lower_lower.restitution`.
        field: String,
        /// What is wrong and what to do.
        message: String,
    },
}

pub(crate) fn invalid(field: &str, message: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        field: field.to_string(),
        message: message.into(),
    }
}

fn positive(field: &str, value: f64, unit: &str) -> Result<(), SceneError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must be a positive finite number of {unit}, got {value}"),
        ))
    }
}

/// The most faces a polygonal side wall may have: beyond it a face is narrower than any
/// sphere's overlap could resolve, and the exact cylinder (the field left out) is the same wall.
pub const MAX_SIDE_FACES: u32 = 100_000;

/// `geometry.side_faces`, when given, is between [`MIN_SIDE_FACES`] and [`MAX_SIDE_FACES`].
fn check_side_faces(side_faces: Option<u32>) -> Result<(), SceneError> {
    match side_faces {
        Some(n) if !(MIN_SIDE_FACES..=MAX_SIDE_FACES).contains(&n) => Err(invalid(
            "geometry.side_faces",
            format!(
                "must be between {MIN_SIDE_FACES} and {MAX_SIDE_FACES} flat faces, got {n}; \
                 leave it out for an exact cylinder"
            ),
        )),
        _ => Ok(()),
    }
}

fn non_negative(field: &str, value: f64, unit: &str) -> Result<(), SceneError> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, format!("must be >= 0 {unit}, got {value}")))
    }
}

fn finite(field: &str, value: f64, unit: &str) -> Result<(), SceneError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must be a finite number of {unit}, got {value}"),
        ))
    }
}

/// Densest packing fraction of equal discs in the plane, pi / (2 sqrt 3).
const HEX_PACKING: f64 = 0.906_899_682_117_108_9;

/// Finest velocity histogram bin (m/s): 65536 dense bins then span +-0.33 m/s, every speed
/// of a vibrated layer, so the histogram stays one fixed array per group.
pub const MIN_PDF_BIN_WIDTH: f64 = 1e-5;
/// Coarsest velocity histogram bin (m/s), about ten times a lower sphere's rms velocity.
pub const MAX_PDF_BIN_WIDTH: f64 = 0.1;

/// Longest scene name (characters).
pub const MAX_NAME_LEN: usize = 64;
/// Longest description (characters).
pub const MAX_DESCRIPTION_LEN: usize = 200;

/// Most time steps of a run (settle + transient + sample) and of a frame stride: 1e11. A run
/// of s46 at its dt takes ~1 us per step natively, so this is over a day of wall time per
/// run, four orders beyond the longest run the project makes (12 s recorded, 1.5e7 steps);
/// it keeps every step count and time n dt exact in f64 (n < 2^53) and far from u64
/// overflow.
pub const MAX_STEPS: u64 = 100_000_000_000;

/// Fewest time steps per drive period 1/f. Velocity Verlet follows a sinusoidal force (the
/// plate-frame gravity LIGGGHTS is given) with an amplitude error (w dt)^2 / 12: 0.13 % at 50
/// steps, 0.8 % at 20 (see [`drive_amplitude_error`]).
pub const MIN_STEPS_PER_DRIVE_PERIOD: f64 = 50.0;

/// Most lattice sites along one axis, and most largest diameters across the cell: 1000. The
/// native neighbour grid has about one column per diameter, so the bound keeps it under 1e6
/// columns; the paper's cells are 5 to 8 diameters across.
pub const MAX_CELL_DIAMETERS: f64 = 1000.0;

/// Most radial cuts r/R of a scene: 64. The paper reports five; a researcher resolving a
/// radial profile finely could want one cut per lower-sphere diameter across the radius of the
/// largest cell the paper uses (about eight), or a few dozen at most. Each cut adds a group to
/// every statistic, file and figure (20000 cuts wrote 1.2 GB), so more is a mistake, not a
/// measurement.
pub const MAX_RADIAL_CUTS: usize = 64;

/// Largest scene file read (bytes): 1 MiB. A preset is about 2 KB and a scene with every
/// optional field and [`MAX_RADIAL_CUTS`] cuts under 5 KB; anything near the bound is not a
/// scene, and a bound keeps a link to a device or a huge file from filling memory.
pub const MAX_SCENE_BYTES: u64 = 1 << 20;

/// Largest seed: i64::MAX. A TOML integer is a signed 64-bit number, so a scene file (and
/// the scene.toml a run records) can hold no larger one; `--seed` takes the same range.
pub const MAX_SEED: u64 = i64::MAX as u64;

/// Relative amplitude error (w dt)^2 / 12 of velocity Verlet driven by a sinusoid sampled
/// `steps_per_period` times per period.
pub fn drive_amplitude_error(steps_per_period: f64) -> f64 {
    (2.0 * std::f64::consts::PI / steps_per_period).powi(2) / 12.0
}

/// Checks a scene name: 1 to [`MAX_NAME_LEN`] characters from `A-Z a-z 0-9 _ -`, the first
/// a letter or digit. The name becomes file and directory names (`out/<name>-<code>/`,
/// `reference/<name>/`, `<name>.py`) and is written into LIGGGHTS decks and YADE scripts, so
/// nothing else is allowed: no path separator or `..`, no space, no line break.
pub fn check_name(name: &str) -> Result<(), SceneError> {
    let rule = format!(
        "must be 1 to {MAX_NAME_LEN} characters from A-Z a-z 0-9 _ -, the first a letter or \
         digit (it names files and directories)"
    );
    let len = name.chars().count();
    let first_ok = name
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphanumeric());
    if len == 0 {
        return Err(invalid("name", format!("{rule}; got an empty name")));
    }
    if len > MAX_NAME_LEN {
        return Err(invalid("name", format!("{rule}; got {len} characters")));
    }
    if let Some(bad) = name
        .chars()
        .find(|&c| !(c.is_ascii_alphanumeric() || c == '_' || c == '-'))
    {
        return Err(invalid(
            "name",
            format!("{rule}; got {name:?}, which has {bad:?}"),
        ));
    }
    if !first_ok {
        return Err(invalid("name", format!("{rule}; got {name:?}")));
    }
    Ok(())
}

/// Whether `c` may appear in a description: anything printable, not a control character (line
/// break, carriage return, tab, escape, ...), a Unicode line or paragraph separator, or an
/// invisible direction or zero-width control (which can make a line read differently from
/// what it is).
fn description_char_ok(c: char) -> bool {
    !(c.is_control()
        || matches!(
            c,
            '\u{2028}' | '\u{2029}' | '\u{200B}'..='\u{200F}' | '\u{202A}'..='\u{202E}'
                | '\u{2066}'..='\u{2069}' | '\u{FEFF}'
        ))
}

/// Checks a description: one line of at most [`MAX_DESCRIPTION_LEN`] characters, none of them
/// refused by [`description_char_ok`].
pub fn check_description(text: &str) -> Result<(), SceneError> {
    let len = text.chars().count();
    if len > MAX_DESCRIPTION_LEN {
        return Err(invalid(
            "description",
            format!("must be one line of at most {MAX_DESCRIPTION_LEN} characters, got {len}"),
        ));
    }
    if let Some((i, c)) = text
        .chars()
        .enumerate()
        .find(|&(_, c)| !description_char_ok(c))
    {
        return Err(invalid(
            "description",
            format!(
                "must be one line without control characters (line break, carriage return, \
                 tab, escape), Unicode line separators or direction controls; character {} is \
                 {:?} (U+{:04X})",
                i + 1,
                c,
                c as u32
            ),
        ));
    }
    Ok(())
}

/// Checks the radial cuts r/R: at most [`MAX_RADIAL_CUTS`], each in (0, 1], in increasing
/// order without repeats (a repeated cut would be a second group of the same name).
pub fn check_radial_cuts(cuts: &[f64]) -> Result<(), SceneError> {
    if cuts.len() > MAX_RADIAL_CUTS {
        return Err(invalid(
            "sampling.radial_cuts",
            format!(
                "{} cuts given; at most {MAX_RADIAL_CUTS} are supported (each cut is a group \
                 in every statistic, file and figure): keep the cuts you will read",
                cuts.len()
            ),
        ));
    }
    for (i, &r) in cuts.iter().enumerate() {
        let field = format!("sampling.radial_cuts[{i}]");
        if !(r > 0.0 && r <= 1.0) {
            return Err(invalid(&field, format!("r/R must lie in (0, 1], got {r}")));
        }
        if i > 0 && r <= cuts[i - 1] {
            return Err(invalid(
                &field,
                format!(
                    "{r} follows {}: give the cuts in increasing order, each once (sort them \
                     and remove repeats)",
                    cuts[i - 1]
                ),
            ));
        }
    }
    Ok(())
}

impl Scene {
    /// Checks every field (ranges, units, combinations); the first problem found is returned.
    /// What needs the contact table derived from the scene belongs to the later stages, which
    /// pass it in, and runs where it belongs in the order of the checks: `derive` (the table,
    /// with the contact formulas' own limits) once the contact fields are checked, `time_step`
    /// (the step against the table's stability limits) once the time fields' form is. Used by
    /// [`crate::valid::ValidScene::new`].
    pub(crate) fn check_fields<T>(
        &self,
        derive: impl FnOnce(&Scene) -> Result<T, SceneError>,
        time_step: impl FnOnce(&Scene, &T) -> Result<(), SceneError>,
    ) -> Result<T, SceneError> {
        check_name(&self.name)?;
        check_description(&self.description)?;
        if self.seed > MAX_SEED {
            return Err(invalid(
                "seed",
                format!(
                    "must lie in 0..={MAX_SEED} (a TOML integer is signed 64-bit), got {}",
                    self.seed
                ),
            ));
        }
        check_radial_cuts(&self.sampling.radial_cuts)?;
        non_negative("gravity", self.gravity, "m/s^2")?;
        positive("drive.frequency", self.drive.frequency, "Hz")?;
        self.validate_gamma()?;
        finite("drive.phase", self.drive.phase, "rad")?;
        if self.drive.phase.abs() > 2.0 * std::f64::consts::PI {
            return Err(invalid(
                "drive.phase",
                format!(
                    "must lie in [-2 pi, 2 pi] rad, got {} (reduce it modulo 2 pi)",
                    self.drive.phase
                ),
            ));
        }
        positive("species.lower.diameter", self.species.lower.diameter, "m")?;
        positive(
            "species.lower.density",
            self.species.lower.density,
            "kg/m^3",
        )?;
        positive("species.tracer.diameter", self.species.tracer.diameter, "m")?;
        positive(
            "species.tracer.density",
            self.species.tracer.density,
            "kg/m^3",
        )?;
        self.validate_geometry()?;
        self.validate_bodies()?;
        self.validate_contact()?;
        let derived = derive(self)?;
        self.validate_time(|scene| time_step(scene, &derived))?;
        self.validate_sampling()?;
        Ok(derived)
    }

    fn validate_gamma(&self) -> Result<(), SceneError> {
        let d = &self.drive;
        match (d.gamma_rms, d.gamma) {
            (Some(_), Some(_)) => Err(invalid(
                "drive.gamma",
                "give either drive.gamma_rms or drive.gamma (with drive.gamma_kind), not both",
            )),
            (None, None) => Err(invalid(
                "drive.gamma",
                "missing: give drive.gamma = <Gamma> with drive.gamma_kind = \"rms\" or \"peak\" \
                 (or the older drive.gamma_rms = <Gamma_rms>)",
            )),
            (Some(_), None) if d.gamma_kind.is_some() => Err(invalid(
                "drive.gamma_kind",
                "goes with drive.gamma; drive.gamma_rms is rms by its name (write drive.gamma \
                 instead of drive.gamma_rms to choose the kind)",
            )),
            (Some(g), None) => non_negative("drive.gamma_rms", g, "(dimensionless)"),
            (None, Some(g)) => non_negative("drive.gamma", g, "(dimensionless)"),
        }
    }

    fn validate_geometry(&self) -> Result<(), SceneError> {
        let d_lower = self.species.lower.diameter;
        let d_max = d_lower.max(self.species.tracer.diameter);
        let (field, across) = match self.geometry {
            Geometry::Circular { radius, side_faces } => {
                positive("geometry.radius", radius, "m")?;
                check_side_faces(side_faces)?;
                ("geometry.radius", 2.0 * radius)
            }
            Geometry::Periodic { lx, ly } => {
                positive("geometry.lx", lx, "m")?;
                positive("geometry.ly", ly, "m")?;
                if lx >= ly {
                    ("geometry.lx", lx)
                } else {
                    ("geometry.ly", ly)
                }
            }
        };
        if across / d_max > MAX_CELL_DIAMETERS {
            return Err(invalid(
                field,
                format!(
                    "the cell is {:.0} sphere diameters across; at most {MAX_CELL_DIAMETERS} are \
                     supported (the neighbour grid has a column per diameter)",
                    across / d_max
                ),
            ));
        }
        if let Arrangement::Hexagonal { nx, ny, spacing } = self.lower_layer.arrangement {
            positive("lower_layer.arrangement.spacing", spacing, "m")?;
            if nx as f64 > MAX_CELL_DIAMETERS || ny as f64 > MAX_CELL_DIAMETERS {
                return Err(invalid(
                    "lower_layer.arrangement",
                    format!("nx = {nx} and ny = {ny} must each be at most {MAX_CELL_DIAMETERS}"),
                ));
            }
        }
        let count = self.lower_count();
        let lower_area = count as f64 * std::f64::consts::PI * 0.25 * d_lower * d_lower;
        match self.geometry {
            Geometry::Circular { radius, .. } => {
                positive("geometry.radius", radius, "m")?;
                if self.species.tracer.diameter >= 2.0 * radius {
                    return Err(invalid(
                        "species.tracer.diameter",
                        format!(
                            "the tracer ({} m) does not fit in a cell of diameter {} m",
                            self.species.tracer.diameter,
                            2.0 * radius
                        ),
                    ));
                }
                let cell_area = std::f64::consts::PI * radius * radius;
                if lower_area > HEX_PACKING * cell_area {
                    let max = (HEX_PACKING * cell_area
                        / (std::f64::consts::PI * 0.25 * d_lower * d_lower))
                        .floor();
                    return Err(invalid(
                        "lower_layer.arrangement.count",
                        format!(
                            "{count} spheres of diameter {d_lower} m cover {:.3} of the cell, more \
                             than a hexagonal monolayer can ({HEX_PACKING:.3}); at most {max} fit by area \
                             (the wall allows fewer in one layer)",
                            lower_area / cell_area
                        ),
                    ));
                }
            }
            Geometry::Periodic { lx, ly } => {
                positive("geometry.lx", lx, "m")?;
                positive("geometry.ly", ly, "m")?;
                let min_period = 2.0 * self.species.tracer.diameter.max(d_lower);
                if lx < min_period || ly < min_period {
                    return Err(invalid(
                        "geometry.lx",
                        format!(
                            "periods ({lx}, {ly}) m must be at least {min_period} m (two of the \
                             largest diameter) for minimum-image contacts"
                        ),
                    ));
                }
                if lower_area > HEX_PACKING * lx * ly * (1.0 + 1e-9) {
                    return Err(invalid(
                        "lower_layer.arrangement",
                        format!("{count} lower spheres do not fit in one layer of {lx} x {ly} m"),
                    ));
                }
            }
        }
        match self.lower_layer.arrangement {
            Arrangement::Random { count } => {
                if count == 0 && self.lower_layer.frozen {
                    return Err(invalid(
                        "lower_layer.frozen",
                        "a frozen layer needs spheres",
                    ));
                }
                if self.lower_layer.frozen {
                    return Err(invalid(
                        "lower_layer.frozen",
                        "a frozen layer must be a hexagonal lattice (a random stack would hang \
                         in the air); use arrangement.kind = \"hexagonal\"",
                    ));
                }
            }
            Arrangement::Hexagonal { nx, ny, spacing } => {
                if nx == 0 || ny == 0 {
                    return Err(invalid("lower_layer.arrangement", "nx and ny must be >= 1"));
                }
                if spacing < d_lower * (1.0 - 1e-9) {
                    return Err(invalid(
                        "lower_layer.arrangement.spacing",
                        format!("{spacing} m is less than the lower diameter {d_lower} m"),
                    ));
                }
                self.validate_lattice_fits(nx, ny, spacing)?;
            }
        }
        Ok(())
    }

    /// Dimers (`lower_layer.body`) where the engine carries them: a random, mobile, even
    /// layer in a circular cell, plain velocity Verlet (with rotation for rigid dimers),
    /// stepped free flight, and the body's own fields ([`Self::validate_body_shape`]).
    fn validate_bodies(&self) -> Result<(), SceneError> {
        let Some(body) = self.lower_layer.body else {
            return Ok(());
        };
        self.validate_body_shape(body)?;
        let refuse = |field: &str, why: &str| {
            Err(invalid(
                field,
                format!("with lower_layer.body = \"{}\": {why}", body.name()),
            ))
        };
        match self.lower_layer.arrangement {
            Arrangement::Random { count } if count % 2 == 0 => {}
            Arrangement::Random { count } => {
                return refuse(
                    "lower_layer.arrangement.count",
                    &format!("{count} spheres do not pair into dimers; give an even count"),
                )
            }
            Arrangement::Hexagonal { .. } => {
                return refuse(
                    "lower_layer.arrangement",
                    "dimers are placed as a random stack; use arrangement.kind = \"random\"",
                )
            }
        }
        if self.lower_layer.frozen {
            return refuse("lower_layer.frozen", "a frozen layer has no bodies to move");
        }
        if let Geometry::Periodic { .. } = self.geometry {
            return refuse(
                "geometry",
                "a dimer straddling a periodic boundary is not carried yet; use a circular cell",
            );
        }
        if self.time.integrator != crate::scene::Integrator::VelocityVerlet {
            return refuse(
                "time.integrator",
                "the onset-resolved and matched schemes are binary-contact fixes, which a \
                 dimer's contacts are not; use \"velocity_verlet\"",
            );
        }
        if !self.contact.rotation && matches!(body, LowerBody::RigidDimer { .. }) {
            return refuse(
                "contact.rotation",
                "a rigid dimer turns under any off-centre force",
            );
        }
        if let Some(mode) = self.time.free_flight.filter(|m| !m.is_stepped()) {
            return refuse(
                "time.free_flight",
                &format!(
                    "\"{}\" keeps no bodies yet; use \"stepped\" or no free_flight line",
                    mode.name()
                ),
            );
        }
        Ok(())
    }

    /// The body's own fields: a rigid dimer's separation between d and 2 d; a loose dimer's
    /// play in (0, d] and its stop restitution in (0, 1].
    fn validate_body_shape(&self, body: LowerBody) -> Result<(), SceneError> {
        let d = self.species.lower.diameter;
        match body {
            LowerBody::RigidDimer { separation } => {
                positive("lower_layer.body.separation", separation, "m")?;
                if !(separation >= d * (1.0 - 1e-12) && separation <= 2.0 * d) {
                    return Err(invalid(
                        "lower_layer.body.separation",
                        format!(
                            "{separation} m must lie between the lower diameter {d} m (spheres \
                             touching) and twice it (the experiment's dimers: d to d + 1.6 mm)"
                        ),
                    ));
                }
            }
            LowerBody::LooseDimer {
                play,
                stop_restitution,
            } => {
                positive("lower_layer.body.play", play, "m")?;
                if play > d {
                    return Err(invalid(
                        "lower_layer.body.play",
                        format!(
                            "{play} m is more than the lower diameter {d} m; the experiment's \
                             play is 1.6 mm"
                        ),
                    ));
                }
                if !(stop_restitution > 0.0 && stop_restitution <= 1.0) {
                    return Err(invalid(
                        "lower_layer.body.stop_restitution",
                        format!("{stop_restitution} must lie in (0, 1]"),
                    ));
                }
            }
        }
        Ok(())
    }

    fn validate_lattice_fits(&self, nx: usize, ny: usize, spacing: f64) -> Result<(), SceneError> {
        let row = spacing * 3f64.sqrt() / 2.0;
        match self.geometry {
            Geometry::Periodic { lx, ly } => {
                let (want_x, want_y) = (nx as f64 * spacing, ny as f64 * row);
                if !ny.is_multiple_of(2) {
                    return Err(invalid(
                        "lower_layer.arrangement.ny",
                        "a periodic hexagonal lattice needs an even number of rows",
                    ));
                }
                if (lx - want_x).abs() > 1e-9 * lx || (ly - want_y).abs() > 1e-9 * ly {
                    return Err(invalid(
                        "geometry",
                        format!(
                            "a periodic {nx} x {ny} lattice of spacing {spacing} m needs lx = \
                             {want_x:.9} m and ly = {want_y:.9} m (nx spacing, ny spacing sqrt(3)/2)"
                        ),
                    ));
                }
            }
            Geometry::Circular { radius, .. } => {
                let half_x = 0.5 * ((nx as f64 - 0.5) * spacing);
                let half_y = 0.5 * ((ny as f64 - 1.0) * row);
                let reach =
                    (half_x * half_x + half_y * half_y).sqrt() + self.species.lower.radius();
                if reach > radius {
                    return Err(invalid(
                        "lower_layer.arrangement",
                        format!("the {nx} x {ny} lattice reaches {reach} m, beyond R = {radius} m"),
                    ));
                }
            }
        }
        Ok(())
    }

    fn validate_contact(&self) -> Result<(), SceneError> {
        let c = &self.contact;
        positive("contact.collision_time", c.collision_time, "s")?;
        non_negative(
            "contact.tangential_stiffness_ratio",
            c.tangential_stiffness_ratio,
            "",
        )?;
        non_negative(
            "contact.tangential_damping_ratio",
            c.tangential_damping_ratio,
            "",
        )?;
        for kind in PairKind::ALL {
            let spec = c.pair(kind);
            let field = format!("contact.{}", kind.field());
            if !(spec.restitution > 0.0 && spec.restitution <= 1.0) {
                return Err(invalid(
                    &format!("{field}.restitution"),
                    format!("restitution must lie in (0, 1], got {}", spec.restitution),
                ));
            }
            non_negative(&format!("{field}.friction"), spec.friction, "")?;
        }
        if !c.tangential_law.is_default() && !c.coulomb_test.is_default() {
            return Err(invalid(
                "contact.coulomb_test",
                format!(
                    "chooses how the spring with history is capped; tangential_law = \"{}\" has \
                     no spring and caps its whole force: omit contact.coulomb_test",
                    c.tangential_law.name()
                ),
            ));
        }
        if let Some(limit) = c.max_overlap_ratio {
            let bound = super::OVERLAP_LIMIT;
            if !(limit > 0.0 && limit < bound) {
                return Err(invalid(
                    "contact.max_overlap_ratio",
                    format!(
                        "must lie in (0, {bound}) (overlap / smaller radius; {bound} is where \
                         the engine reports a blow-up), got {limit}; omit it for the default \
                         {}",
                        super::DEFAULT_MAX_OVERLAP_RATIO
                    ),
                ));
            }
        }
        finite(
            "virtual_floor.height_factor",
            self.virtual_floor.height_factor,
            "tracer diameters",
        )?;
        if self.virtual_floor.enabled
            && !(self.virtual_floor.height_factor > 0.5 && self.virtual_floor.height_factor < 10.0)
        {
            return Err(invalid(
                "virtual_floor.height_factor",
                format!(
                    "must lie in (0.5, 10) tracer diameters, got {}",
                    self.virtual_floor.height_factor
                ),
            ));
        }
        Ok(())
    }

    fn validate_time(
        &self,
        time_step: impl FnOnce(&Scene) -> Result<(), SceneError>,
    ) -> Result<(), SceneError> {
        let t = &self.time;
        match (t.dt, t.steps_per_collision) {
            (Some(_), Some(_)) => {
                return Err(invalid(
                    "time",
                    "give either `dt` or `steps_per_collision`, not both",
                ))
            }
            (None, None) => {
                return Err(invalid(
                    "time",
                    "give the time step as `dt` (s) or `steps_per_collision` (dt = t_c / n)",
                ))
            }
            (Some(dt), None) => positive("time.dt", dt, "s")?,
            (None, Some(n)) => positive("time.steps_per_collision", n, "")?,
        }
        time_step(self)?;
        if let Some(mode) = t.free_flight.filter(|m| !m.is_stepped()) {
            if self.drive.frame == crate::scene::Frame::Plate {
                return Err(invalid(
                    "time.free_flight",
                    format!(
                        "\"{}\" needs drive.frame = \"lab\": in the plate frame gravity varies \
                         with the drive, so free flight is not a parabola; use the lab frame, \
                         free_flight = \"stepped\" or no free_flight line (the plate frame's \
                         default is stepped)",
                        mode.name()
                    ),
                ));
            }
        }
        let dt = self.dt();
        non_negative("time.settle", t.settle, "s")?;
        non_negative("time.transient", t.transient, "s")?;
        positive("time.sample", t.sample, "s")?;
        let total = t.settle + t.transient + t.sample;
        let steps = total / dt;
        if steps.is_nan() || steps > MAX_STEPS as f64 {
            return Err(invalid(
                "time",
                format!(
                    "settle + transient + sample = {total:e} s is {steps:.3e} steps of dt = \
                     {dt:.4e} s; at most {MAX_STEPS:.0e} steps are run ({:.4e} s at this dt): \
                     shorten the phases (or --duration)",
                    MAX_STEPS as f64 * dt
                ),
            ));
        }
        let per_period = 1.0 / (self.drive.frequency * dt);
        if per_period.is_nan() || per_period < MIN_STEPS_PER_DRIVE_PERIOD {
            return Err(invalid(
                "drive.frequency",
                format!(
                    "the drive period 1/f = {:.4e} s is {per_period:.3} steps of dt = {dt:.4e} s; \
                     at least {MIN_STEPS_PER_DRIVE_PERIOD} are needed (velocity Verlet's drive \
                     amplitude error (w dt)^2/12 is then {:.2} % or less): lower the frequency \
                     or dt",
                    1.0 / self.drive.frequency,
                    100.0 * drive_amplitude_error(MIN_STEPS_PER_DRIVE_PERIOD)
                ),
            ));
        }
        Ok(())
    }

    fn validate_sampling(&self) -> Result<(), SceneError> {
        let s = &self.sampling;
        positive("sampling.fps", s.fps, "1/s")?;
        positive("sampling.pdf_bin_width", s.pdf_bin_width, "m/s")?;
        if !(s.pdf_bin_width >= MIN_PDF_BIN_WIDTH && s.pdf_bin_width <= MAX_PDF_BIN_WIDTH) {
            return Err(invalid(
                "sampling.pdf_bin_width",
                format!(
                    "must lie in [{MIN_PDF_BIN_WIDTH:e}, {MAX_PDF_BIN_WIDTH:e}] m/s, got {} m/s \
                     (pdfs are rebinned to 0.2 sigma; finer bins only cost memory, coarser ones \
                     cannot resolve a layer's velocities)",
                    s.pdf_bin_width
                ),
            ));
        }
        let stride = 1.0 / (s.fps * self.dt());
        if stride.is_nan() || stride > MAX_STEPS as f64 {
            return Err(invalid(
                "sampling.fps",
                format!(
                    "{} frames/s is one frame every {stride:.3e} steps; at most {MAX_STEPS:.0e}",
                    s.fps
                ),
            ));
        }
        if 1.0 / s.fps < self.dt() {
            return Err(invalid(
                "sampling.fps",
                format!(
                    "{} frames/s is faster than one frame per step (dt = {:e} s)",
                    s.fps,
                    self.dt()
                ),
            ));
        }
        if self.steps_for(self.time.sample) < 2 * self.frame_stride() {
            return Err(invalid(
                "time.sample",
                "records fewer than two camera frames",
            ));
        }
        Ok(())
    }
}
