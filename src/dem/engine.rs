//! The step loop: kick, drift, (rebuild neighbours), forces, kick, watch for blow-ups, record.
//!
//! `Engine<N, T, B>` is monomorphised over the normal law, the tangential law and the boundary,
//! so a frictionless periodic scene runs a loop with no tangential, rotation or side-wall code.

use super::boundary::Boundary;
use super::forces::{self, Coefficients, Diagnostics, ForceParams, WallHistory};
use super::integrator::{kick_and_drift, runaway_particle, walls_and_kick, KickReport, Pass};
use super::neighbours::NeighbourList;
use super::state::{Particles, TRACER};
use super::walls::{PlateDrive, PlateState};
use crate::contact::normal::NormalLaw;
use crate::contact::tangential::TangentialLaw;
use crate::contact::PairKind;
use crate::scene::placement::Placement;
use crate::trajectory::{Frame, FrameError, FrameSink, TrajectoryHeader};
use crate::valid::ValidScene;
use std::marker::PhantomData;

/// A run that cannot go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A particle's speed left the physical range or became NaN.
    #[error(
        "blow-up at step {step} (t = {time:.6} s): {species} particle {particle} reached speed \
         {speed:.3e} m/s (limit {limit:.3e} m/s); reduce the time step (time.steps_per_collision) \
         or check the contact parameters"
    )]
    Runaway {
        /// Step at which it was seen.
        step: u64,
        /// Time of that step (s).
        time: f64,
        /// Particle index (scene order).
        particle: usize,
        /// "lower" or "tracer".
        species: &'static str,
        /// Its speed (m/s).
        speed: f64,
        /// The bound it broke (m/s).
        limit: f64,
    },
    /// Two bodies overlap by more than the physical bound.
    #[error(
        "blow-up at step {step} (t = {time:.6} s): {species} particle {particle} overlaps {with} \
         by {ratio:.3} of its radius (limit {limit}); the springs are too soft for this impact \
         or the time step too large"
    )]
    Overlap {
        /// Step at which it was seen.
        step: u64,
        /// Time of that step (s).
        time: f64,
        /// Particle index (scene order).
        particle: usize,
        /// "lower" or "tracer".
        species: &'static str,
        /// What it overlaps.
        with: String,
        /// Overlap / its radius.
        ratio: f64,
        /// The bound it broke.
        limit: f64,
    },
    /// The frame sink refused a frame (the run stops there).
    #[error("{0}")]
    Refused(#[from] FrameError),
}

pub use crate::scene::OVERLAP_LIMIT;

/// The neighbour list's skin in lower-sphere diameters (besides the frozen layer's travel with
/// the plate). The list holds the pairs within r_i + r_j + look-ahead + skin and is rebuilt
/// once some pair may have closed the skin. A thinner skin lists fewer pairs and rebuilds more
/// often: on s46, a dilute layer, 0.04 lists 1.0 pairs per sphere-step against 1.7 at 0.15,
/// which makes a whole run about 9 % cheaper; 0.02 and 0.07 gain no more, and ph's
/// close-packed layer is indifferent (docs/performance.md). The skin never changes the
/// forces: a listed pair that does not touch adds nothing, and the touching ones are summed
/// in list order.
pub const SKIN_PER_DIAMETER: f64 = 0.04;

/// The native engine for one scene.
pub struct Engine<N: NormalLaw, T: TangentialLaw, B: Boundary> {
    /// Particle state.
    pub particles: Particles,
    list: NeighbourList,
    walls: WallHistory,
    params: ForceParams,
    boundary: B,
    drive: PlateDrive,
    dt: f64,
    v_max: f64,
    /// Steps taken so far; the time is `step * dt`.
    pub step: u64,
    diag: Diagnostics,
    plate: PlateState,
    laws: PhantomData<(N, T)>,
}

fn species_name(s: u8) -> &'static str {
    if s == TRACER {
        "tracer"
    } else {
        "lower"
    }
}

impl<N: NormalLaw, T: TangentialLaw, B: Boundary> Engine<N, T, B> {
    /// Sets up the engine from a validated scene (its contact table and dt) and its placement.
    pub fn new(
        scene: &ValidScene,
        placement: &Placement,
        boundary: B,
        lo: [f64; 2],
        extent: [f64; 2],
    ) -> Self {
        let table = scene.table();
        let drive = PlateDrive::of(scene);
        let particles = Particles::new(scene, placement, &drive);
        let dt = scene.dt();
        let c = |kind| Coefficients::for_step::<N>(table.get(kind), dt);
        let params = ForceParams {
            pair: [c(PairKind::LowerLower), c(PairKind::LowerTracer)],
            plate: [c(PairKind::LowerPlate), c(PairKind::TracerPlate)],
            side: [c(PairKind::LowerWall), c(PairKind::TracerWall)],
            floor: scene
                .virtual_floor
                .enabled
                .then(|| (c(PairKind::TracerFloor), scene.floor_offset())),
        };
        let r_max = scene
            .species
            .lower
            .radius()
            .max(scene.species.tracer.radius());
        let d_low = scene.species.lower.diameter;
        let frozen_travel =
            if scene.lower_layer.frozen && scene.drive.frame == crate::scene::Frame::Lab {
                2.0 * drive.amplitude
            } else {
                0.0
            };
        let skin = SKIN_PER_DIAMETER * d_low + frozen_travel;
        let periodic = !B::HAS_SIDE_WALL;
        let n = particles.len();
        let plate_speed = drive.amplitude * drive.omega;
        // 100 times the larger of the plate speed, the free-fall speed over a diameter and 0.1 m/s.
        let v_max = 100.0 * plate_speed.max((scene.gravity * d_low).sqrt()).max(0.1);
        let mut engine = Engine {
            particles,
            list: NeighbourList::new(
                lo,
                extent,
                periodic,
                r_max,
                (N::lookahead(scene.dt()), skin),
            ),
            walls: WallHistory::new(n),
            params,
            boundary,
            drive,
            dt: scene.dt(),
            v_max,
            step: 0,
            diag: Diagnostics {
                overlap_limit: OVERLAP_LIMIT,
                ..Diagnostics::default()
            },
            plate: drive.at(0.0),
            laws: PhantomData,
        };
        engine
            .list
            .rebuild(&engine.particles, &engine.boundary, engine.plate.z);
        engine.compute_forces();
        engine
    }

    /// The forces of the current state: pairs, then each particle's walls (kept for the next
    /// opening kick).
    fn compute_forces(&mut self) {
        self.pair_forces();
        self.walls_and_kick(0.0, Pass::WallsOnly);
    }

    fn pair_forces(&mut self) {
        forces::pair_forces::<N, T, B>(
            &mut self.particles,
            &mut self.list,
            &self.params,
            &self.boundary,
            self.plate,
            self.dt,
            &mut self.diag,
        );
    }

    fn walls_and_kick(&mut self, dt_kick: f64, pass: Pass) -> KickReport {
        walls_and_kick::<N, T, B>(
            &mut self.particles,
            &mut self.walls,
            &self.params,
            &self.boundary,
            self.plate,
            (dt_kick, self.dt),
            self.v_max,
            &mut self.diag,
            pass,
        )
    }

    /// Time of the current state (s), computed as step * dt so the plate phase stays exact.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    /// Advances one step; the velocities are then those of the new step.
    pub fn advance(&mut self) -> Result<(), SimError> {
        self.advance_steps(1)
    }

    /// Advances `steps` steps with the closing and opening half kicks between them fused; the
    /// velocities are then those of the last step.
    pub fn advance_steps(&mut self, steps: u64) -> Result<(), SimError> {
        if steps == 0 {
            return Ok(());
        }
        let half = 0.5 * self.dt;
        // Each pass kicks and then drifts with the kicked velocities, so the travel it reports
        // is noted before the neighbour check of the step it moved into.
        let mut report = kick_and_drift(
            &mut self.particles,
            half,
            self.dt,
            self.plate.gravity_z,
            self.v_max,
            T::ACTIVE,
            &self.boundary,
        );
        for k in 0..steps {
            self.list.note_travel(report.max_speed2.sqrt() * self.dt);
            self.step += 1;
            self.plate = self.drive.at(self.time());
            if self.list.needs_rebuild(self.plate.z) {
                self.list
                    .rebuild(&self.particles, &self.boundary, self.plate.z);
            }
            self.pair_forces();
            report = if k + 1 == steps {
                self.walls_and_kick(half, Pass::Close)
            } else {
                self.walls_and_kick(self.dt, Pass::Continue)
            };
            if let Some(fault) = self.diag.fault {
                return Err(self.overlap_error(fault));
            }
            if report.runaway {
                return Err(self.runaway_error());
            }
        }
        Ok(())
    }

    fn runaway_error(&self) -> SimError {
        let i =
            runaway_particle(&self.particles, self.v_max).unwrap_or(self.particles.first_mobile);
        SimError::Runaway {
            step: self.step,
            time: self.time(),
            particle: i,
            species: species_name(self.particles.species[i]),
            speed: self.particles.vel[i].norm(),
            limit: self.v_max,
        }
    }

    fn overlap_error(&self, fault: forces::OverlapFault) -> SimError {
        let with = match fault.other {
            Some(j) => format!("{} particle {j}", species_name(self.particles.species[j])),
            None => "a wall".to_string(),
        };
        SimError::Overlap {
            step: self.step,
            time: self.time(),
            particle: fault.particle,
            species: species_name(self.particles.species[fault.particle]),
            with,
            ratio: fault.ratio,
            limit: OVERLAP_LIMIT,
        }
    }

    /// Largest overlap / radius seen so far.
    pub fn max_overlap_ratio(&self) -> f64 {
        self.diag.max_overlap_ratio
    }

    /// Sphere pairs evaluated and sphere-pair contacts so far, each summed over steps
    /// ([`Diagnostics`]).
    pub fn pair_counts(&self) -> (u64, u64) {
        (self.diag.pairs_evaluated, self.diag.pair_contacts)
    }

    /// Number of neighbour-list builds so far.
    pub fn list_builds(&self) -> u64 {
        self.list.builds
    }

    /// Writes the current state into `frame` (scene order; frozen spheres at their moving
    /// positions).
    pub fn fill_frame(&self, frame: &mut Frame) {
        let p = &self.particles;
        frame.step = self.step;
        frame.time = self.time();
        frame.positions.clear();
        frame.velocities.clear();
        for i in 0..p.len() {
            if i < p.first_mobile {
                let x = p.pos[i];
                frame.positions.push([x[0], x[1], x[2] + self.plate.z]);
                frame.velocities.push([0.0, 0.0, self.plate.vz]);
            } else {
                frame.positions.push(p.pos[i].into());
                frame.velocities.push(p.vel[i].into());
            }
        }
    }

    /// Advances `steps` steps without recording, telling `progress` the step count about
    /// every `report_every` steps.
    pub fn advance_by(
        &mut self,
        steps: u64,
        report_every: u64,
        progress: &mut dyn FnMut(u64),
    ) -> Result<(), SimError> {
        let end = self.step + steps;
        while self.step < end {
            let chunk = (end - self.step).min(report_every.max(1));
            self.advance_steps(chunk)?;
            progress(self.step);
        }
        Ok(())
    }

    /// Records the current state, then `intervals` times advances `stride` steps and records
    /// again (intervals + 1 frames in all).
    pub fn record(
        &mut self,
        intervals: u64,
        stride: u64,
        header: &TrajectoryHeader,
        sink: &mut dyn FrameSink,
        progress: &mut dyn FnMut(u64),
    ) -> Result<(), SimError> {
        let mut frame = Frame {
            step: 0,
            time: 0.0,
            positions: Vec::new(),
            velocities: Vec::new(),
        };
        self.fill_frame(&mut frame);
        sink.frame(header, &frame)?;
        for _ in 0..intervals {
            self.advance_steps(stride)?;
            self.fill_frame(&mut frame);
            sink.frame(header, &frame)?;
            progress(self.step);
        }
        Ok(())
    }
}
