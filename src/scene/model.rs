//! The scene's data model. Every quantity is SI; each field's doc gives its unit.

use serde::{Deserialize, Serialize};

/// A complete, code-independent description of one simulation case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short name used in file names, directory names and tables: 1 to 64 characters from
    /// `A-Z a-z 0-9 _ -`, the first a letter or digit ([`crate::scene::check_name`]).
    pub name: String,
    /// One line saying what the case is: at most 200 characters, no control characters (no
    /// line break, tab or escape) and no Unicode line separators or bidirectional controls.
    #[serde(default)]
    pub description: String,
    /// Seed of the portable RNG (ChaCha8) used for the initial placement; run k of an ensemble
    /// uses stream k of this seed.
    pub seed: u64,
    /// Gravitational acceleration g along -z (m/s^2).
    pub gravity: f64,
    /// The cell.
    pub geometry: Geometry,
    /// The plate's motion.
    pub drive: Drive,
    /// Sizes and densities.
    pub species: SpeciesTable,
    /// The lower layer's start and mobility.
    pub lower_layer: LowerLayer,
    /// The contact model and per-pair parameters.
    pub contact: ContactSpec,
    /// The tracer-only floor.
    pub virtual_floor: VirtualFloor,
    /// Time step and phases.
    pub time: TimeSpec,
    /// The camera.
    pub sampling: Sampling,
}

/// The horizontal boundary of the cell. The plate is the plane z = z_p(t) in every case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Geometry {
    /// A circular cell centred on the origin with a cylindrical side wall that moves with the
    /// plate. Open top.
    Circular {
        /// Inner radius R of the side wall (m).
        radius: f64,
        /// The side wall as this many flat faces tangent to the circle of radius R (a
        /// regular polygon circumscribing it, at least [`MIN_SIDE_FACES`]), as YADE builds it;
        /// absent, an exact cylinder. Native and YADE only. Omitted from the canonical TOML
        /// when absent, so scenes written before the field existed keep their hash.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        side_faces: Option<u32>,
    },
    /// A rectangular box [0, lx) x [0, ly), periodic in x and y, no side wall. Open top.
    Periodic {
        /// Period along x (m).
        lx: f64,
        /// Period along y (m).
        ly: f64,
    },
}

/// The fewest flat faces a polygonal side wall may have (`geometry.side_faces`).
pub const MIN_SIDE_FACES: u32 = 8;

/// Sinusoidal plate motion z_p(t) = A sin(2 pi f t + phase).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// Shaking frequency f (Hz).
    pub frequency: f64,
    /// Dimensionless rms acceleration Gamma_rms = A_rms (2 pi f)^2 / g; peak amplitude
    /// A = sqrt(2) A_rms. The form the presets use; exactly one of `gamma_rms` and `gamma`
    /// is given. Omitted from the canonical TOML when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma_rms: Option<f64>,
    /// Dimensionless acceleration Gamma, rms or peak as `gamma_kind` says ([`Drive::amplitude`]).
    /// Omitted from the canonical TOML when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
    /// What `gamma` measures: "rms" (the default, what `gamma_rms` means) or "peak". Only
    /// with `gamma`. Omitted from the canonical TOML when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma_kind: Option<GammaKind>,
    /// Phase of the plate at t = 0 (rad).
    #[serde(default)]
    pub phase: f64,
    /// The frame the equations of motion are integrated in.
    #[serde(default)]
    pub frame: Frame,
}

/// Which acceleration the drive's Gamma is (the paper's experiment quotes Gamma_rms; its
/// simulation's "Gamma = 2" does not say).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GammaKind {
    /// Gamma = A_rms w^2 / g = A w^2 / (sqrt(2) g).
    #[default]
    Rms,
    /// Gamma = A w^2 / g, the peak acceleration.
    Peak,
}

impl GammaKind {
    /// The scene's spelling, "rms" or "peak".
    pub fn name(self) -> &'static str {
        match self {
            GammaKind::Rms => "rms",
            GammaKind::Peak => "peak",
        }
    }
}

/// Lab frame: the plate, wall and floor move. Plate frame: they are static and gravity is
/// g_eff(t) = g - A w^2 sin(w t + phase) (the rigid cell's rest frame). Horizontal positions
/// and velocities are identical in both frames; z and vz are plate-relative in the plate frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Frame {
    /// The lab's rest frame: plate, wall and floor move.
    #[default]
    Lab,
    /// The plate's rest frame: walls static, gravity modulated.
    Plate,
}

/// The two species of the bilayer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeciesTable {
    /// Spheres of the lower layer (steel in the paper).
    pub lower: Species,
    /// The single upper-layer tracer (Delrin in the paper).
    pub tracer: Species,
}

/// One species of sphere.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Species {
    /// Diameter d (m).
    pub diameter: f64,
    /// Mass density rho (kg/m^3); mass m = rho pi d^3 / 6.
    pub density: f64,
}

impl Species {
    /// Radius d/2 (m).
    pub fn radius(&self) -> f64 {
        0.5 * self.diameter
    }
    /// Mass m = rho pi d^3 / 6 (kg).
    pub fn mass(&self) -> f64 {
        self.density * std::f64::consts::PI * self.diameter.powi(3) / 6.0
    }
    /// Moment of inertia of a solid sphere, 2/5 m r^2 (kg m^2).
    pub fn inertia(&self) -> f64 {
        0.4 * self.mass() * self.radius().powi(2)
    }
}

/// How the lower layer starts and whether it moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LowerLayer {
    /// The initial arrangement.
    pub arrangement: Arrangement,
    /// A frozen layer moves rigidly with the plate (kinematic) and is never integrated.
    #[serde(default)]
    pub frozen: bool,
    /// How the lower layer's spheres are joined into bodies ([`LowerBody`]); None (the field
    /// absent from the file): every lower sphere is a body of its own. Written to a scene file
    /// only when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<LowerBody>,
}

/// The bodies the lower layer's spheres form. The experiment's layer is of dimers, "two
/// spheres each of diameter d = 3.2 mm and loosely connected by a metal rod that allowed the
/// two spheres to separate up to 1.6 mm" (Combs et al.); the paper's simulation replaced them by
/// single spheres and a virtual floor. The physics and the numerics are in `docs/dimers.md`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum LowerBody {
    /// Spheres 2k and 2k + 1 of the lower layer form rigid dimer k: their centres are held
    /// `separation` (m) apart, an axisymmetric rigid body (`crate::dem::rigid`). The loose
    /// dimer's limit at a fixed separation; s = d + play / 2 = 4.0 mm is the experiment's
    /// middle, d and d + play its bounds. `lower_layer.arrangement.count` counts spheres (46
    /// for 23 dimers) and must be even.
    RigidDimer {
        /// Distance of the two centres, s (m), at least the lower spheres' diameter.
        separation: f64,
    },
    /// Spheres 2k and 2k + 1 of the lower layer are free spheres held by a one-sided tether
    /// (`crate::dem::tether`): their centres may come as close as touching (d) and separate up
    /// to d + `play`, where the tether stops them as a contact would (duration
    /// `contact.collision_time`, restitution `stop_restitution`). The experiment's play is
    /// 1.6 mm. The rod is not a body (docs/dimers.md 3.2: its spheres shield it).
    LooseDimer {
        /// Largest gap between the two spheres' surfaces (m): the tether length is d + play.
        play: f64,
        /// Restitution of the tether's stop (a steel rod's head on a steel sphere: not in the
        /// paper; 0.3 is the lower-lower pair's, the paper's "dissipative nature of the dimers").
        stop_restitution: f64,
    },
}

impl LowerBody {
    /// The scene's name of the body kind.
    pub fn name(self) -> &'static str {
        match self {
            LowerBody::RigidDimer { .. } => "rigid_dimer",
            LowerBody::LooseDimer { .. } => "loose_dimer",
        }
    }
}

/// Initial arrangement of the lower layer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Arrangement {
    /// `count` spheres placed at random without overlap, stacked in as many layers as needed
    /// (one layer cannot reach coverage 0.73 by random placement), then settled by the run's
    /// settle phase.
    Random {
        /// Number of lower spheres.
        count: usize,
    },
    /// A hexagonal lattice of `nx` x `ny` spheres, resting on the plate. Rows run along x with
    /// spacing `spacing` (m); row separation spacing sqrt(3)/2; odd rows shifted by half a
    /// spacing. In a periodic box the box must hold the lattice exactly.
    Hexagonal {
        /// Spheres per row.
        nx: usize,
        /// Rows (even in a periodic box).
        ny: usize,
        /// Centre-to-centre distance within a row (m); at least the lower diameter.
        spacing: f64,
    },
}

/// Whether the total normal force may become attractive at the end of a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NormalForceSetting {
    /// F_n = k_n delta + gamma_n d(delta)/dt may become negative (the textbook model).
    Attractive,
    /// F_n = max(0, k_n delta + gamma_n d(delta)/dt); the contact ends when the force vanishes.
    Clipped,
}

/// The contact model and its per-pair parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Normal-force setting; k_n and gamma_n are derived for it so the set restitution comes out.
    pub normal_force: NormalForceSetting,
    /// Duration of a binary collision t_c (s), the same for every pair; fixes the stiffness.
    pub collision_time: f64,
    /// Tangential stiffness ratio k_t / k_n (dimensionless).
    pub tangential_stiffness_ratio: f64,
    /// Tangential damping ratio gamma_t / gamma_n (dimensionless).
    pub tangential_damping_ratio: f64,
    /// What the Coulomb test compares with mu |F_n| (default: the elastic part, as LIGGGHTS and
    /// YADE do). Omitted from the canonical TOML at its default, so scenes written before the
    /// field existed keep their hash.
    #[serde(default, skip_serializing_if = "CoulombTest::is_default")]
    pub coulomb_test: CoulombTest,
    /// The tangential force law ([`crate::contact::tangential`] has the formulas): the spring
    /// with history (the default), viscous friction capped by Coulomb, or pure Coulomb
    /// sliding. Omitted from the canonical TOML at its default, so scenes written before the
    /// field existed keep their hash.
    #[serde(default, skip_serializing_if = "TangentialLawKind::is_default")]
    pub tangential_law: TangentialLawKind,
    /// Whether the spheres rotate (default: true). False: every sphere's angular velocity
    /// stays zero (an infinite moment of inertia: torques are not integrated), the tangential
    /// force still acts on the centre of mass, and a contact's tangential effective mass is
    /// m_eff instead of 2/7 m_eff ([`crate::contact::PairParams::m_t`]). LIGGGHTS: `fix nve`
    /// instead of `fix nve/sphere`; YADE: `State.blockedDOFs = "XYZ"`. Omitted from the
    /// canonical TOML at its default, so scenes written before the field existed keep their
    /// hash.
    #[serde(
        default = "rotation_default",
        skip_serializing_if = "is_rotation_default"
    )]
    pub rotation: bool,
    /// Lower sphere with lower sphere.
    pub lower_lower: PairSpec,
    /// Lower sphere with the tracer.
    pub lower_tracer: PairSpec,
    /// Lower sphere with the plate.
    pub lower_plate: PairSpec,
    /// Tracer with the plate.
    pub tracer_plate: PairSpec,
    /// Lower sphere with the side wall (circular cells).
    pub lower_wall: PairSpec,
    /// Tracer with the side wall (circular cells).
    pub tracer_wall: PairSpec,
    /// Tracer with the virtual floor.
    pub tracer_floor: PairSpec,
    /// Largest overlap a native run may reach, as a fraction of the smaller radius of the
    /// touching pair (dimensionless: overlap / radius; a wall counts as infinitely large).
    /// Omitted (the default): [`DEFAULT_MAX_OVERLAP_RATIO`]. A run that goes beyond it is an
    /// error, not a result: setting a larger value, below the blow-up bound 0.5, is the
    /// explicit opt-in to softer springs. Checked on the native engine's measured overlap;
    /// LIGGGHTS and YADE do not report theirs. Omitted from the canonical TOML when absent,
    /// so scenes written before the field existed keep their hash.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_overlap_ratio: Option<f64>,
}

/// Default limit of the largest overlap / smaller radius in a native run: 2 % (1 % of the
/// diameter, the usual soft-sphere rule of thumb).
///
/// Why 2 %: the linear spring-dashpot stands for hard steel and Delrin spheres, whose
/// Hertzian overlaps at the drive's impact speeds (~0.1 m/s) are ~1e-3 of a radius; the
/// presets' springs (t_c = 2e-5 s) are chosen to give overlaps of that size
/// (`docs/scenes.md`). The contact law fixes restitution and contact time whatever the
/// stiffness, but the geometry assumes the overlap is negligible: centre distances, the
/// heights of spheres on each other and on the virtual floor, the lever arm r - delta/2 of
/// friction torques are all off by delta/2r to delta/r. The statistics notice overlaps well
/// below 2 % (`docs/results.md`, "Soft springs and the overlap limit"), so the limit marks
/// where a run is plainly no longer the scene it claims to be, not where softness stops
/// mattering (for that, rerun with a smaller t_c and compare).
pub const DEFAULT_MAX_OVERLAP_RATIO: f64 = 0.02;

/// Largest overlap / smaller radius (dimensionless) before a contact counts as a blow-up: the
/// native engine stops there whatever `contact.max_overlap_ratio` says, so that bound must lie
/// below it.
pub const OVERLAP_LIMIT: f64 = 0.5;

/// The default of [`ContactSpec::rotation`]: the spheres rotate.
pub const DEFAULT_ROTATION: bool = true;

fn rotation_default() -> bool {
    DEFAULT_ROTATION
}

fn is_rotation_default(rotation: &bool) -> bool {
    *rotation == DEFAULT_ROTATION
}

impl ContactSpec {
    /// The largest overlap / smaller radius a native run may reach: `max_overlap_ratio` or
    /// [`DEFAULT_MAX_OVERLAP_RATIO`].
    pub fn overlap_limit(&self) -> f64 {
        self.max_overlap_ratio.unwrap_or(DEFAULT_MAX_OVERLAP_RATIO)
    }
}

/// The force the Coulomb friction test caps: [`crate::contact::tangential`] has the formulas.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CoulombTest {
    /// The elastic shear force alone (LIGGGHTS 3.8 and YADE): the dashpot is added uncapped
    /// while sticking and dropped while sliding.
    #[default]
    ElasticPart,
    /// The whole tangential force, spring plus dashpot (strict Coulomb); native engine only.
    TotalForce,
}

impl CoulombTest {
    /// True for the default, [`CoulombTest::ElasticPart`].
    pub fn is_default(&self) -> bool {
        *self == CoulombTest::default()
    }
}

/// Which tangential law the contacts use (formulas in [`crate::contact::tangential`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TangentialLawKind {
    /// Spring k_t with history plus dashpot gamma_t, Coulomb-capped as `coulomb_test` says
    /// (LIGGGHTS `tangential history`, YADE ViscElPhys).
    #[default]
    SpringHistory,
    /// F_t = -min(gamma_t |v_t|, mu |F_n|) v_t/|v_t|: no spring, no history (LIGGGHTS
    /// `tangential no_history`; YADE cannot express it).
    ViscousCoulomb,
    /// F_t = -mu |F_n| v_t/|v_t|, regularised by the time step (native engine only).
    Sliding,
}

impl TangentialLawKind {
    /// True for the default, [`TangentialLawKind::SpringHistory`].
    pub fn is_default(&self) -> bool {
        *self == TangentialLawKind::default()
    }

    /// The scene's spelling, e.g. "spring_history".
    pub fn name(self) -> &'static str {
        match self {
            TangentialLawKind::SpringHistory => "spring_history",
            TangentialLawKind::ViscousCoulomb => "viscous_coulomb",
            TangentialLawKind::Sliding => "sliding",
        }
    }
}

/// Material parameters of one pair.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairSpec {
    /// Normal coefficient of restitution e, in (0, 1].
    pub restitution: f64,
    /// Coulomb friction coefficient mu >= 0: |F_t| <= mu |F_n|.
    pub friction: f64,
}

/// The tracer-only plane that stands for the dimers' connecting rods.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VirtualFloor {
    /// Whether the floor exists.
    pub enabled: bool,
    /// The tracer touches the floor when its centre is less than `height_factor` d_tracer above
    /// the plate: the plane sits at z_p + (height_factor - 1/2) d_tracer. Paper: 0.93.
    pub height_factor: f64,
}

/// Time step and run phases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Time step as a fraction of the collision time: dt = t_c / steps_per_collision.
    /// Exactly one of `steps_per_collision` and `dt` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps_per_collision: Option<f64>,
    /// Absolute time step (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Time-integration scheme of the native engine (LIGGGHTS and YADE always use plain
    /// velocity Verlet).
    #[serde(default)]
    pub integrator: Integrator,
    /// How the native engine advances a sphere in free flight ([`FreeFlight`]); None (the
    /// field absent from the file): the engine's default for the scene's frame,
    /// [`Scene::free_flight`]. Written to a scene file only when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_flight: Option<FreeFlight>,
    /// Settling time with the plate shaking, not recorded (s).
    pub settle: f64,
    /// Further unrecorded time to forget the initial state (s).
    pub transient: f64,
    /// Recorded time (s).
    pub sample: f64,
}

/// The native engine's scheme: velocity Verlet (kick-drift-kick, as LIGGGHTS and YADE), with
/// the normal force evaluated at the step, or with the contact's start and end resolved
/// within the step ([`crate::contact::normal::OnsetResolved`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Plain velocity Verlet, the force evaluated at the step.
    #[default]
    VelocityVerlet,
    /// Discrete-exact coefficients, contact ends resolved within the step. Binary contacts
    /// only: second order on an isolated head-on pair, but first order like plain Verlet on
    /// multi-contact and oblique impacts (`docs/impacts/`), and biased on the many-body statistics (lower-layer <v^2> +3.3 % at
    /// n = 25, `reference/tradeoff/`); not the default.
    OnsetResolved,
    /// Plain velocity Verlet with (k_n, gamma_n) matched to its discrete map
    /// ([`crate::contact::normal::discrete_exact`]): inside a contact the overlap at the steps
    /// is the exact damped oscillation, so the dashpot's O(dt) lag on the half-step velocity
    /// is gone; the contact's start and end stay at the steps, an error whose sign depends on
    /// the onset phase and which averages out over many impacts. The tangential coefficients
    /// keep their ratios to the normal ones. A binary-contact fix: in the many-body layer it
    /// overshoots (s46 lower-layer <v^2> +3.0 % at n = 25 and +2.2 % at n = 50 against plain
    /// Verlet at n = 100, `reference/tradeoff/`); not the default.
    VelocityVerletMatched,
}

impl Integrator {
    /// Every scheme, the default first.
    pub const ALL: [Integrator; 3] = [
        Integrator::VelocityVerlet,
        Integrator::OnsetResolved,
        Integrator::VelocityVerletMatched,
    ];

    /// The scheme's name as a scene file spells it.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::VelocityVerlet => "velocity_verlet",
            Integrator::OnsetResolved => "onset_resolved",
            Integrator::VelocityVerletMatched => "velocity_verlet_matched",
        }
    }
}

/// How the native engine advances a sphere that touches nothing (lab frame only).
///
/// The default ([`Scene::free_flight`]) is `ClosedForm` in the lab frame and `Stepped` in the
/// plate frame. Until 2026-12-22 it was `Stepped` everywhere: a stored scene without the
/// field that was run before then was stepped, and its run records name the scheme
/// (`velocity_verlet`, not `velocity_verlet+closed_form`; see `crate::reference::check`).
///
/// Under constant gravity velocity Verlet is exact for a free sphere: x + v t + g t^2/2,
/// v + g t, spin unchanged. `ClosedForm` therefore leaves a sphere that is not in contact,
/// and provably cannot touch anything before its wake time, on that arc, and steps only the
/// others, on the same time grid (`crate::dem::free_flight`): in exact arithmetic it is plain
/// velocity Verlet, only rounding differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FreeFlight {
    /// Every mobile sphere stepped at every step (plain velocity Verlet, the baseline of every
    /// engine comparison; the default in the plate frame).
    Stepped,
    /// Free spheres advanced in closed form between wake times (the default in the lab
    /// frame).
    ClosedForm,
    /// `ClosedForm`, and every sleeping sphere is also checked at every step: the run fails
    /// on the first contact that appears on one (the tests' checking mode; slow).
    ClosedFormChecked,
}

impl FreeFlight {
    /// Every mode, the baseline first.
    pub const ALL: [FreeFlight; 3] = [
        FreeFlight::Stepped,
        FreeFlight::ClosedForm,
        FreeFlight::ClosedFormChecked,
    ];

    /// The mode's name as a scene file spells it.
    pub fn name(self) -> &'static str {
        match self {
            FreeFlight::Stepped => "stepped",
            FreeFlight::ClosedForm => "closed_form",
            FreeFlight::ClosedFormChecked => "closed_form_checked",
        }
    }

    /// True for plain velocity Verlet (every sphere stepped).
    pub fn is_stepped(&self) -> bool {
        *self == FreeFlight::Stepped
    }
}

/// How the camera samples the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sampling {
    /// Camera frame rate (1/s). The frame stride is round(1 / (fps dt)) steps; the actual frame
    /// interval stride * dt is used for velocities and reported.
    pub fps: f64,
    /// Radial cuts r/R: samples whose particle centre lies within r of the cell centre
    /// (circular cells only; the full cell is always reported as well).
    pub radial_cuts: Vec<f64>,
    /// Width of the velocity histogram bins (m/s); pdfs are rebinned in v/sigma on output.
    pub pdf_bin_width: f64,
}

impl Drive {
    /// Angular frequency w = 2 pi f (rad/s).
    pub fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.frequency
    }
    /// The dimensionless acceleration and what it measures: `gamma_rms` as rms, or `gamma`
    /// with `gamma_kind` (default rms). NaN if neither is given (refused by validation).
    pub fn gamma_and_kind(&self) -> (f64, GammaKind) {
        match (self.gamma_rms, self.gamma) {
            (Some(g), _) => (g, GammaKind::Rms),
            (None, Some(g)) => (g, self.gamma_kind.unwrap_or_default()),
            (None, None) => (f64::NAN, GammaKind::Rms),
        }
    }

    /// Peak amplitude A (m) of the plate, for every code: A = Gamma g / w^2 when Gamma is the
    /// peak acceleration, A = sqrt(2) Gamma g / w^2 when it is the rms one (a sinusoid's rms
    /// is its peak over sqrt 2).
    pub fn amplitude(&self, gravity: f64) -> f64 {
        let (gamma, kind) = self.gamma_and_kind();
        let peak = match kind {
            GammaKind::Rms => std::f64::consts::SQRT_2 * gamma,
            GammaKind::Peak => gamma,
        };
        peak * gravity / self.omega().powi(2)
    }
}

impl Scene {
    /// How the native engine advances free spheres: `time.free_flight` when given, else the
    /// default, closed form in the lab frame and stepped in the plate frame (where gravity
    /// follows the drive and a free path is no parabola).
    pub fn free_flight(&self) -> FreeFlight {
        self.time
            .free_flight
            .unwrap_or(match (self.drive.frame, self.lower_layer.body) {
                // Closed-form free flight keeps no bodies yet (docs/dimers.md, commit 6).
                (_, Some(_)) | (Frame::Plate, None) => FreeFlight::Stepped,
                (Frame::Lab, None) => FreeFlight::ClosedForm,
            })
    }

    /// The time step dt (s).
    pub fn dt(&self) -> f64 {
        match (self.time.dt, self.time.steps_per_collision) {
            (Some(dt), _) => dt,
            (None, Some(n)) => self.contact.collision_time / n,
            (None, None) => f64::NAN, // refused by validation
        }
    }

    /// Steps between camera frames, round(1 / (fps dt)), at least 1.
    pub fn frame_stride(&self) -> u64 {
        ((1.0 / (self.sampling.fps * self.dt())).round() as u64).max(1)
    }

    /// The actual interval between recorded frames, stride * dt (s).
    pub fn frame_interval(&self) -> f64 {
        self.frame_stride() as f64 * self.dt()
    }

    /// Number of steps of a phase of duration `seconds`, rounded to whole frames. Validation
    /// bounds every phase by [`crate::scene::MAX_STEPS`]; outside it the count saturates
    /// instead of wrapping.
    pub fn steps_for(&self, seconds: f64) -> u64 {
        let stride = self.frame_stride();
        ((seconds / self.dt() / stride as f64).round() as u64).saturating_mul(stride)
    }

    /// Number of lower-layer spheres (saturating; validation bounds nx and ny).
    pub fn lower_count(&self) -> usize {
        match self.lower_layer.arrangement {
            Arrangement::Random { count } => count,
            Arrangement::Hexagonal { nx, ny, .. } => nx.saturating_mul(ny),
        }
    }

    /// Radius R of a circular cell (m), or None in a periodic box.
    pub fn cell_radius(&self) -> Option<f64> {
        match self.geometry {
            Geometry::Circular { radius, .. } => Some(radius),
            Geometry::Periodic { .. } => None,
        }
    }

    /// Flat faces of a polygonal side wall, or None for an exact cylinder or a periodic box.
    pub fn side_faces(&self) -> Option<u32> {
        match self.geometry {
            Geometry::Circular { side_faces, .. } => side_faces,
            Geometry::Periodic { .. } => None,
        }
    }

    /// Periods (lx, ly) of a periodic box (m), or None in a circular cell.
    pub fn periods(&self) -> Option<(f64, f64)> {
        match self.geometry {
            Geometry::Periodic { lx, ly } => Some((lx, ly)),
            Geometry::Circular { .. } => None,
        }
    }

    /// Height of the virtual floor's plane above the plate, (h - 1/2) d_tracer (m).
    pub fn floor_offset(&self) -> f64 {
        (self.virtual_floor.height_factor - 0.5) * self.species.tracer.diameter
    }
}
