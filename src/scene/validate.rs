//! Scene validation: every refusal names the field and says what to do.

use super::{Arrangement, Geometry, Scene};
use crate::contact::ContactTable;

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

fn invalid(field: &str, message: impl Into<String>) -> SceneError {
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

fn non_negative(field: &str, value: f64, unit: &str) -> Result<(), SceneError> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, format!("must be >= 0 {unit}, got {value}")))
    }
}

/// Densest packing fraction of equal discs in the plane, pi / (2 sqrt 3).
const HEX_PACKING: f64 = 0.906_899_682_117_108_9;

impl Scene {
    /// Checks every field; the first problem found is returned.
    pub fn validate(&self) -> Result<(), SceneError> {
        non_negative("gravity", self.gravity, "m/s^2")?;
        positive("drive.frequency", self.drive.frequency, "Hz")?;
        non_negative("drive.gamma_rms", self.drive.gamma_rms, "(dimensionless)")?;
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
        self.validate_contact()?;
        self.validate_time()?;
        self.validate_sampling()
    }

    fn validate_geometry(&self) -> Result<(), SceneError> {
        let d_lower = self.species.lower.diameter;
        let count = self.lower_count();
        let lower_area = count as f64 * std::f64::consts::PI * 0.25 * d_lower * d_lower;
        match self.geometry {
            Geometry::Circular { radius } => {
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
            Geometry::Circular { radius } => {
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
        for kind in crate::contact::PairKind::ALL {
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
        ContactTable::from_scene(self).map_err(|(field, e)| invalid(&field, e.to_string()))?;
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

    fn validate_time(&self) -> Result<(), SceneError> {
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
        let table = ContactTable::from_scene(self).map_err(|(f, e)| invalid(&f, e.to_string()))?;
        let (limit, kind) = table.stability_limit();
        let dt = self.dt();
        if dt > limit {
            let field = if t.dt.is_some() {
                "time.dt"
            } else {
                "time.steps_per_collision"
            };
            return Err(invalid(
                field,
                format!(
                    "dt = {dt:.4e} s exceeds the velocity-Verlet stability limit {limit:.4e} s \
                     of the {} contact (2 (sqrt(1 + zeta^2) - zeta) / w0); the largest allowed \
                     dt is {limit:.4e} s, i.e. steps_per_collision >= {:.3}",
                    kind.field(),
                    self.contact.collision_time / limit
                ),
            ));
        }
        non_negative("time.settle", t.settle, "s")?;
        non_negative("time.transient", t.transient, "s")?;
        positive("time.sample", t.sample, "s")?;
        Ok(())
    }

    fn validate_sampling(&self) -> Result<(), SceneError> {
        let s = &self.sampling;
        positive("sampling.fps", s.fps, "1/s")?;
        positive("sampling.pdf_bin_width", s.pdf_bin_width, "m/s")?;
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
        for (i, &r) in s.radial_cuts.iter().enumerate() {
            if !(r > 0.0 && r <= 1.0) {
                return Err(invalid(
                    &format!("sampling.radial_cuts[{i}]"),
                    format!("r/R must lie in (0, 1], got {r}"),
                ));
            }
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
