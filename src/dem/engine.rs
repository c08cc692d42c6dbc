//! The step loop: kick, drift, (rebuild neighbours), forces, kick, watch for blow-ups, record.
//!
//! `Engine<N, T, B>` is monomorphised over the normal law, the tangential law and the boundary,
//! so a frictionless periodic scene runs a loop with no tangential, rotation or side-wall code.

use super::boundary::Boundary;
use super::forces::{self, Diagnostics, ForceParams, WallHistory};
use super::free_flight::{
    Sleepers, Surroundings, FIRST_PAUSE_WINDOWS, GATE_WINDOW_STEPS, MARGIN_PER_DIAMETER,
    MAX_PAUSE_WINDOWS, MIN_SLEEP_STEPS, PAUSE_ABOVE_STEPPED,
};
use super::integrator::{kick_and_drift, runaway_particle, walls_and_kick, KickReport, Pass};
use super::neighbours::NeighbourList;
use super::rigid::Dimers;
use super::state::{reorder_tail, Particles};
use super::tether::Tethers;
use super::walls::{PlateDrive, PlateState};
use crate::contact::normal::NormalLaw;
use crate::contact::tangential::TangentialLaw;
use crate::contact::SpeciesTable;
use crate::scene::placement::Placement;
use crate::scene::LowerBody;
use crate::trajectory::{Frame, FrameError, FrameSink, TrajectoryHeader};
use crate::valid::ValidScene;
use nalgebra::Vector3;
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
    /// The checking mode of closed-form free flight found a sleeping sphere within reach of
    /// something: a wake step was not conservative (a bug, never physics).
    #[error(
        "missed contact at step {step} (t = {time:.9} s): sleeping {species} particle {particle} \
         is within reach of {with}; the closed-form free flight let it sleep through a contact \
         (report this with the scene; free_flight = \"stepped\" avoids it)"
    )]
    MissedContact {
        /// Step at which it was seen.
        step: u64,
        /// Time of that step (s).
        time: f64,
        /// Particle index (scene order).
        particle: usize,
        /// "lower" or "tracer".
        species: &'static str,
        /// What it touches.
        with: String,
    },
    /// The frame sink refused a frame (the run stops there).
    #[error(transparent)]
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

/// From this many mobile spheres on, the engine may renumber them in the order of the
/// neighbour grid's cells ([`NeighbourList::cell_order`]), so that the pair loop reads
/// neighbours that sit close in memory. It considers it at its first list build and then at a
/// build once the bound on any sphere's travel since the last look exceeds one cell, and
/// renumbers when the cell order brings the listed pairs' indices closer: their summed index
/// gap |i - j| below [`RENUMBER_GAIN`] times the present one. Below this count the particles
/// stay in scene order, and a run's bits are those of an engine that never renumbers (every
/// paper scene: 47 to 65 spheres). Measured on periodic close-packed layers whose particle
/// order was shuffled (docs/performance.md): +4 % per particle-step at 1025 spheres, within
/// the noise, +16 % at 4097 and +43 % at 16385 against the lattice order. 2048 spheres fill
/// about 440 kB of particle arrays and wall histories (217 bytes each), near a core's 512 KiB
/// L2 cache. Closed-form free flight (the default in the lab frame) keeps the scene order, its
/// bookkeeping being per index: a large lab-frame scene renumbers only with `free_flight =
/// "stepped"` (the plate frame always steps).
pub const RENUMBER_MIN_MOBILE: usize = 2048;

/// The cell order replaces the present one only when it brings the listed pairs' summed
/// index gap below this fraction of the present gap. A lattice's own row order is as local
/// as the cell order and is kept (the cell order costs it about 5 %, docs/performance.md); a
/// shuffled or fluidised order is far from it.
pub const RENUMBER_GAIN: f64 = 0.75;

/// When and how the mobile spheres were last renumbered.
#[derive(Debug, Clone)]
struct Renumbering {
    /// The travel bound (m) after which to look again.
    interval: f64,
    /// The bound on any sphere's travel since the last look (m).
    since: f64,
    /// The fraction of the present index gap below which the cell order is taken.
    gain: f64,
    /// Renumberings so far.
    count: u64,
    /// Scratch: the old index of each new mobile index.
    order: Vec<u32>,
    /// Scratch: the new index of each old index.
    new_of_old: Vec<u32>,
}

/// Index lists closed-form free flight reuses from step to step.
#[derive(Debug, Clone, Default)]
struct FreeFlightScratch {
    fast: Vec<u32>,
    slept: Vec<u32>,
    round: Vec<(u32, u64)>,
    partners: Vec<u32>,
}

/// The native engine for one scene.
pub struct Engine<N: NormalLaw, T: TangentialLaw, B: Boundary> {
    /// Particle state, in the engine's order: scene order unless renumbered
    /// ([`RENUMBER_MIN_MOBILE`]); [`Engine::scene_index`] maps it back.
    pub particles: Particles,
    /// The scene index (placement order) of each particle of [`Engine::particles`].
    scene_index: Vec<u32>,
    renumbering: Option<Renumbering>,
    list: NeighbourList,
    walls: WallHistory,
    params: ForceParams<N, T>,
    /// The scene's species (names, for messages).
    species: SpeciesTable,
    boundary: B,
    drive: PlateDrive,
    dt: f64,
    v_max: f64,
    /// Steps taken so far; the time is `step * dt`.
    pub step: u64,
    diag: Diagnostics,
    plate: PlateState,
    /// Closed-form free flight's bookkeeping; None for plain velocity Verlet.
    sleepers: Option<Sleepers>,
    /// The wake bounds' reach beyond contact: the law's look-ahead and the margin (m).
    wake_reach: f64,
    /// Closed-form free flight's scratch lists of particle indices.
    scratch: FreeFlightScratch,
    /// The lower layer's rigid dimers, if its spheres form them (`lower_layer.body`).
    dimers: Option<Dimers>,
    /// The tethers of the lower layer's loose dimers, if its spheres form them.
    tethers: Option<Tethers>,
    laws: PhantomData<(N, T)>,
}

impl<N: NormalLaw, T: TangentialLaw, B: Boundary> Engine<N, T, B> {
    /// The name of species `s` ("lower", "tracer"), for messages.
    fn species_name(&self, s: u8) -> &'static str {
        self.species.species()[s as usize].name
    }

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
        let species = table.species().clone();
        let particles = Particles::new(scene, &species, placement, &drive);
        let dt = scene.dt();
        let floor_height = scene.virtual_floor.enabled.then(|| scene.floor_offset());
        let params = ForceParams::for_step(table, floor_height, dt);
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
        let dimers = match scene.lower_layer.body {
            Some(LowerBody::RigidDimer { separation }) if particles.dimer_members > 0 => Some(
                Dimers::of_members(&particles, particles.dimer_members / 2, separation),
            ),
            _ => None,
        };
        let tethers = match scene.lower_layer.body {
            Some(LowerBody::LooseDimer {
                play,
                stop_restitution,
            }) if scene.lower_count() > 0 => Some(
                Tethers::new(
                    scene.lower_count() / 2,
                    d_low,
                    1.0 / particles.inv_mass[0],
                    play,
                    stop_restitution,
                    scene.contact.collision_time,
                )
                .expect("a validated scene's stop has a restitution in (0, 1] and t_c > 0"),
            ),
            _ => None,
        };
        let bodies = dimers.is_some() || tethers.is_some();
        let free_flight = scene.free_flight();
        // Closed-form free flight keeps no bodies (validation refuses the pair).
        let sleepers = (!free_flight.is_stepped() && !bodies).then(|| {
            let checked = free_flight == crate::scene::FreeFlight::ClosedFormChecked;
            Sleepers::new(&particles, 0, &drive, scene.dt(), checked)
        });
        // Closed-form free flight keeps the scene order (its bookkeeping is per index).
        // Nor does renumbering (a dimer's members are particles 2k and 2k + 1).
        let renumber =
            sleepers.is_none() && !bodies && particles.mobile().len() >= RENUMBER_MIN_MOBILE;
        let renumbering = renumber.then(|| Renumbering {
            interval: 0.0,
            since: f64::INFINITY,
            gain: RENUMBER_GAIN,
            count: 0,
            order: Vec::new(),
            new_of_old: Vec::new(),
        });
        let mut engine = Engine {
            scene_index: (0..n as u32).collect(),
            renumbering,
            particles,
            list: NeighbourList::new(
                lo,
                extent,
                periodic,
                r_max,
                (N::lookahead(scene.dt()), skin),
            ),
            walls: WallHistory::new(n, boundary.side_faces()),
            params,
            species,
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
            sleepers,
            wake_reach: N::lookahead(scene.dt()) + MARGIN_PER_DIAMETER * d_low,
            scratch: FreeFlightScratch::default(),
            dimers,
            tethers,
            laws: PhantomData,
        };
        if let Some(r) = &mut engine.renumbering {
            r.interval = engine.list.cell_width();
        }
        // The first build lists the pairs by which the scene's order is judged.
        engine.rebuild_list();
        if let Some(s) = &mut engine.sleepers {
            s.index_partners(&engine.list, n);
        }
        engine.compute_forces();
        engine
    }

    /// Rebuilds the neighbour list, then looks at the particles' order when it is due
    /// ([`RENUMBER_MIN_MOBILE`]).
    fn rebuild_list(&mut self) {
        let travel = self.list.travel();
        self.list
            .rebuild(&self.particles, &self.boundary, self.plate.z);
        if let Some(r) = &mut self.renumbering {
            r.since += travel;
            if r.since > r.interval {
                self.renumber_if_closer();
            }
        }
    }

    /// Renumbers the mobile spheres in cell order if that brings the listed pairs' indices
    /// closer ([`RENUMBER_GAIN`]): the particle arrays, their wall histories and scene
    /// indices, and the pair lists with their histories.
    fn renumber_if_closer(&mut self) {
        let Some(r) = &mut self.renumbering else {
            return;
        };
        r.since = 0.0;
        let first = self.particles.first_mobile;
        self.list.cell_order(&self.particles, &mut r.order);
        r.new_of_old.clear();
        r.new_of_old.extend(0..self.particles.len() as u32);
        for (k, &old) in r.order.iter().enumerate() {
            r.new_of_old[old as usize] = (first + k) as u32;
        }
        let (now, then) = (
            self.list.index_gap(None),
            self.list.index_gap(Some(&r.new_of_old)),
        );
        // (With an infinite gain, as in the tests, 0 * inf is NaN and the order is taken.)
        if then as f64 >= r.gain * now as f64 {
            return;
        }
        self.particles.reorder_mobile(&r.order);
        self.walls.reorder_mobile(first, &r.order);
        reorder_tail(&mut self.scene_index, first, &r.order);
        self.list.renumber(&r.new_of_old);
        r.count += 1;
    }

    /// The scene index (placement order) of particle `i` of [`Engine::particles`].
    pub fn scene_index(&self, i: usize) -> usize {
        self.scene_index[i] as usize
    }

    /// How often the spheres were renumbered so far ([`RENUMBER_MIN_MOBILE`]).
    pub fn renumberings(&self) -> u64 {
        self.renumbering.as_ref().map_or(0, |r| r.count)
    }

    /// The forces of the current state: pairs, then each particle's walls (kept for the next
    /// opening kick).
    fn compute_forces(&mut self) {
        self.pair_forces();
        self.walls_and_kick(0.0, Pass::WallsOnly);
    }

    fn pair_forces(&mut self) {
        self.pair_forces_of(None);
        if let Some(tethers) = &self.tethers {
            tethers.add_forces(&mut self.particles);
        }
    }

    /// The pair forces of the selected pairs (indices into the mobile and the frozen list;
    /// None: all of them, plain Verlet).
    fn pair_forces_of(&mut self, selection: Option<(&[u32], &[u32])>) {
        forces::pair_forces::<N, T, B>(
            &mut self.particles,
            &mut self.list,
            selection,
            &self.params,
            &self.boundary,
            self.plate,
            self.dt,
            &mut self.diag,
        );
    }

    /// The wall contacts and the kick of `pass` over the mobile spheres; with dimers, their
    /// members' walls, then the free spheres' pass, then the dimers' kick (and drift).
    fn walls_and_kick(&mut self, dt_kick: f64, pass: Pass) -> KickReport {
        let mobile = self.particles.mobile();
        let Some(mut dimers) = self.dimers.take() else {
            return self.walls_pass(mobile, dt_kick, pass);
        };
        let members = dimers.members();
        let free = members.end.max(mobile.start)..mobile.end;
        self.walls_pass(members, dt_kick, Pass::WallsOnly);
        let mut report = self.walls_pass(free, dt_kick, pass);
        if pass != Pass::WallsOnly {
            let timing = (dt_kick, (pass == Pass::Continue).then_some(self.dt));
            let g = self.plate.gravity_z;
            let bodies = dimers.kick_and_drift(&mut self.particles, timing, g, self.v_max);
            report = report.merged(bodies);
        }
        self.dimers = Some(dimers);
        report
    }

    /// [`walls_and_kick`] over `spheres`.
    fn walls_pass(
        &mut self,
        spheres: std::ops::Range<usize>,
        dt_kick: f64,
        pass: Pass,
    ) -> KickReport {
        walls_and_kick::<N, T, B, _>(
            &mut self.particles,
            spheres,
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

    /// The opening half kick and the drift of the mobile spheres (and dimers) from the forces
    /// they hold, before the first step of [`Self::plain_steps`].
    fn kick_and_drift_mobile(&mut self, half: f64) -> KickReport {
        let mobile = self.particles.mobile();
        let free = match &self.dimers {
            Some(d) => d.members().end.max(mobile.start)..mobile.end,
            None => mobile,
        };
        let report = kick_and_drift(
            &mut self.particles,
            free,
            half,
            self.dt,
            self.plate.gravity_z,
            self.v_max,
            T::ACTIVE,
            &self.boundary,
        );
        match &mut self.dimers {
            Some(d) => {
                let timing = (half, Some(self.dt));
                let g = self.plate.gravity_z;
                report.merged(d.kick_and_drift(&mut self.particles, timing, g, self.v_max))
            }
            None => report,
        }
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
        if let Some(mut sleepers) = self.sleepers.take() {
            let result = self.gated_free_flight_steps(&mut sleepers, steps);
            self.sleepers = Some(sleepers);
            return result;
        }
        self.plain_steps(steps)
    }

    /// Plain velocity Verlet over every mobile sphere for `steps` steps (at least 1).
    fn plain_steps(&mut self, steps: u64) -> Result<(), SimError> {
        let half = 0.5 * self.dt;
        // Each pass kicks and then drifts with the kicked velocities, so the travel it reports
        // is noted before the neighbour check of the step it moved into.
        let mut report = self.kick_and_drift_mobile(half);
        for k in 0..steps {
            self.list.note_travel(report.max_speed2.sqrt() * self.dt);
            self.step += 1;
            self.plate = self.drive.at(self.time());
            if self.list.needs_rebuild(self.plate.z) {
                self.rebuild_list();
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

    /// Closed-form free flight in windows of [`GATE_WINDOW_STEPS`]: a window in which more than
    /// [`PAUSE_ABOVE_STEPPED`] of the sphere-steps were stepped anyway (a dense layer, where
    /// the bookkeeping costs more than the sleeps save) pauses the scheme for some windows,
    /// every sphere awake and stepped by the plain loop; the pause doubles while the scheme
    /// keeps failing, up to [`MAX_PAUSE_WINDOWS`]. The checking mode never pauses.
    fn gated_free_flight_steps(&mut self, s: &mut Sleepers, steps: u64) -> Result<(), SimError> {
        let mobile = self.particles.mobile().len() as u64;
        let mut left = steps;
        while left > 0 {
            let now = left.min(s.gate.window_left);
            if s.gate.paused_windows > 0 {
                self.plain_steps(now)?;
                s.sphere_steps.0 += mobile * now;
                s.sphere_steps.1 += mobile * now;
            } else {
                self.free_flight_steps(s, now)?;
            }
            left -= now;
            s.gate.window_left -= now;
            if s.gate.window_left == 0 {
                self.close_gate_window(s);
            }
        }
        Ok(())
    }

    /// At the end of a gate window: pauses the scheme if it stepped too much, or resumes it
    /// when a pause is over.
    fn close_gate_window(&mut self, s: &mut Sleepers) {
        let gate = &mut s.gate;
        gate.window_left = GATE_WINDOW_STEPS;
        if gate.paused_windows > 0 {
            gate.paused_windows -= 1;
            if gate.paused_windows == 0 {
                // The next window is judged on its own steps, not the pause's.
                gate.counted = s.sphere_steps;
                self.resume_free_flight(s);
            }
            return;
        }
        let (all, stepped) = (
            s.sphere_steps.0 - gate.counted.0,
            s.sphere_steps.1 - gate.counted.1,
        );
        gate.counted = s.sphere_steps;
        if !s.checked && stepped as f64 > PAUSE_ABOVE_STEPPED * all as f64 {
            gate.paused_windows = gate.pause;
            gate.pause = (2 * gate.pause).min(MAX_PAUSE_WINDOWS);
            self.pause_free_flight(s);
        } else {
            gate.pause = FIRST_PAUSE_WINDOWS;
        }
    }

    /// Wakes every sleeper (between calls: full-step velocities, the sleepers' materialized)
    /// for a pause of the scheme; free, they carry no force.
    fn pause_free_flight(&mut self, s: &mut Sleepers) {
        let sleeping: Vec<usize> = s.sleeping().collect();
        for i in sleeping {
            self.particles.force[i] = Vector3::zeros();
            self.particles.torque[i] = Vector3::zeros();
            s.wake(i, self.step, (self.particles.pos[i], self.particles.vel[i]));
        }
    }

    /// Resumes the scheme after a pause: every sphere anchored where it is, the partners
    /// indexed from the list the plain steps may have rebuilt.
    fn resume_free_flight(&mut self, s: &mut Sleepers) {
        for i in self.particles.mobile() {
            s.anchor(i, self.step, (self.particles.pos[i], self.particles.vel[i]));
        }
        s.lower_deviation_bounds();
        s.index_partners(&self.list, self.particles.len());
        s.awake_changed = true;
    }

    /// [`Engine::advance_steps`] with closed-form free flight ([`super::free_flight`]): the same
    /// kick-drift-kick loop over the stepped spheres and their pairs; the sleepers wake at their
    /// wake steps, and whatever breaks a wake bound's assumption recomputes it first.
    fn free_flight_steps(&mut self, s: &mut Sleepers, steps: u64) -> Result<(), SimError> {
        let (dt, half) = (self.dt, 0.5 * self.dt);
        let mut report = kick_and_drift(
            &mut self.particles,
            s.awake.iter().map(|&i| i as usize),
            half,
            dt,
            self.plate.gravity_z,
            self.v_max,
            T::ACTIVE,
            &self.boundary,
        );
        let mobile = self.particles.mobile().len() as u64;
        let mut k = 0;
        while k < steps {
            let idle = self.idle_steps(s, steps - k);
            if idle > 0 {
                self.step += idle;
                k += idle;
                s.sphere_steps.0 += mobile * idle;
                continue;
            }
            let awake_speed = report.max_speed2.sqrt();
            self.list.note_travel(awake_speed.max(s.sleeper_speed) * dt);
            self.step += 1;
            self.plate = s.clock.at(&self.drive, self.step);
            let mut scratch = std::mem::take(&mut self.scratch);
            let lift = Vector3::new(0.0, 0.0, half * self.plate.gravity_z);
            let state = (&self.particles.pos[..], &self.particles.vel[..]);
            s.off_their_arcs(state, self.step, lift, &mut scratch.fast);
            for &j in &scratch.fast {
                scratch.partners.clear();
                scratch
                    .partners
                    .extend_from_slice(s.partners_of(j as usize));
                self.rebound_at(s, &scratch.partners, self.step);
            }
            if self.list.needs_rebuild(self.plate.z) {
                self.materialize_sleepers(s);
                self.rebuild_list();
                s.refresh_sleeper_speed();
                s.reindex_partners(&self.list, self.particles.len(), &mut scratch.fast);
                self.rebound_at(s, &scratch.fast, self.step);
                s.lower_deviation_bounds();
                s.awake_changed = true;
            }
            self.scratch = scratch;
            while let Some(i) = s.pop_due(self.step) {
                self.wake_sphere(s, i);
            }
            if s.checked {
                self.check_sleepers(s)?;
            }
            if s.awake_changed {
                s.select_pairs(&self.list);
            }
            s.sphere_steps.0 += mobile;
            s.sphere_steps.1 += s.awake.len() as u64;
            self.pair_forces_of(Some((&s.mobile_pairs, &s.frozen_pairs)));
            let last = k + 1 == steps;
            let (dt_kick, pass) = if last {
                (half, Pass::Close)
            } else {
                (dt, Pass::Continue)
            };
            report = walls_and_kick::<N, T, B, _>(
                &mut self.particles,
                s.awake.iter().map(|&i| i as usize),
                &mut self.walls,
                &self.params,
                &self.boundary,
                self.plate,
                (dt_kick, dt),
                self.v_max,
                &mut self.diag,
                pass,
            );
            if let Some(fault) = self.diag.fault {
                return Err(self.overlap_error(fault));
            }
            if report.runaway {
                return Err(self.runaway_error());
            }
            if !last {
                self.put_free_spheres_to_sleep(s);
            }
            k += 1;
        }
        self.materialize_sleepers(s);
        Ok(())
    }

    /// With every mobile sphere asleep (and nothing frozen, nor the checking mode), the steps
    /// of the `remaining` that can pass without any work: none wakes and the list stays valid
    /// through them; their travel is noted. The last step is always left to the loop (its
    /// closing half kick). 0 when some sphere is stepped.
    fn idle_steps(&mut self, s: &Sleepers, remaining: u64) -> u64 {
        if !s.awake.is_empty() || s.checked || self.particles.first_mobile > 0 {
            return 0;
        }
        let per_step = s.sleeper_speed * self.dt;
        let mut idle = (remaining - 1).min(self.list.steps_before_rebuild(per_step));
        if let Some(wake) = s.next_wake() {
            idle = idle.min(wake.saturating_sub(self.step + 1));
        }
        self.list.note_travel(per_step * idle as f64);
        idle
    }

    fn surroundings(&self) -> Surroundings<'_, B> {
        Surroundings {
            boundary: &self.boundary,
            drive: &self.drive,
            reach: self.wake_reach,
            floor: self.params.floor_height,
            feels_floor: &self.params.feels_floor,
            dt: self.dt,
        }
    }

    /// Wakes sleeper `i` at the present step, before its forces: its position on the arc and
    /// the half-step velocity the stepped spheres hold there (v - g dt/2 along z); its
    /// sleeping partners, which took it for asleep, are bounded again.
    fn wake_sphere(&mut self, s: &mut Sleepers, i: usize) {
        let (x, v) = s.state_of(i, self.step, self.dt, &self.boundary);
        let p = &mut self.particles;
        p.pos[i] = x;
        p.vel[i] = v + Vector3::new(0.0, 0.0, 0.5 * self.plate.gravity_z * -self.dt);
        p.force[i] = Vector3::zeros();
        p.torque[i] = Vector3::zeros();
        s.wake(i, self.step, (x, v));
        let mut partners = std::mem::take(&mut self.scratch.partners);
        partners.clear();
        partners.extend_from_slice(s.partners_of(i));
        self.rebound_at(s, &partners, self.step);
        self.scratch.partners = partners;
    }

    /// After a step's kick and drift (positions at the next step, half-step velocities), puts
    /// to sleep the stepped spheres due for a try that cannot touch anything for at least
    /// [`MIN_SLEEP_STEPS`]: anchored at the next step with their full-step velocity (no force
    /// acts there), their open contacts' histories zeroed as plain Verlet zeroes them.
    ///
    /// Two free spheres close together would keep each other awake if each bounded the other
    /// as a stepped sphere, so the candidates are taken for asleep together: each is bounded
    /// against the others' arcs, those that cannot sleep are dropped, and the rest are bounded
    /// again until none is dropped; every wake step then rests on the arcs of spheres that do
    /// sleep.
    fn put_free_spheres_to_sleep(&mut self, s: &mut Sleepers) {
        let next = self.step + 1;
        let mut scratch = std::mem::take(&mut self.scratch);
        let candidates = &mut scratch.slept;
        candidates.clear();
        candidates.extend(
            s.awake
                .iter()
                .filter(|&&i| s.may_try(i as usize, self.step)),
        );
        if candidates.is_empty() {
            self.scratch = scratch;
            return;
        }
        let lift = Vector3::new(0.0, 0.0, 0.5 * self.dt * self.plate.gravity_z);
        for &i in candidates.iter() {
            let i = i as usize;
            s.suppose_asleep(
                i,
                next,
                (self.particles.pos[i], self.particles.vel[i] + lift),
            );
        }
        let at = self.surroundings();
        let round = &mut scratch.round;
        loop {
            round.clear();
            let mut dropped = false;
            for &i in candidates.iter() {
                let i = i as usize;
                let state = (s.arc[i].pos, s.arc[i].vel);
                let bound = s.first_contact_bound(&self.particles, i, state, next, &at);
                let wake = Sleepers::wake_step(next, bound, self.dt);
                if wake < next + MIN_SLEEP_STEPS {
                    s.keep_awake(i);
                    s.tried(i, self.step);
                    dropped = true;
                } else {
                    round.push((i as u32, wake));
                }
            }
            candidates.clear();
            candidates.extend(round.iter().map(|&(i, _)| i));
            if !dropped || candidates.is_empty() {
                break;
            }
        }
        for &(i, wake) in round.iter() {
            let i = i as usize;
            let state = (s.arc[i].pos, s.arc[i].vel);
            s.put_to_sleep(i, next, state, wake);
        }
        for &i in candidates.iter() {
            self.forget_contacts(i as usize);
            scratch.partners.clear();
            scratch
                .partners
                .extend_from_slice(s.partners_of(i as usize));
            self.rebound_at(s, &scratch.partners, next);
        }
        self.scratch = scratch;
    }

    /// [`Engine::rebound_sleepers`] of `partners` at step `step` (the next one, after a drift).
    fn rebound_at(&self, s: &mut Sleepers, partners: &[u32], step: u64) {
        let at = self.surroundings();
        for &j in partners {
            let j = j as usize;
            if !s.asleep[j] {
                continue;
            }
            let state = s.state_of(j, step, self.dt, &self.boundary);
            let bound = s.first_contact_bound(&self.particles, j, state, step, &at);
            let wake = Sleepers::wake_step(step, bound, self.dt);
            s.reschedule(j, step, state.1, wake);
        }
    }

    /// Zeroes the tangential histories of particle `i`'s contacts, all open.
    fn forget_contacts(&mut self, i: usize) {
        self.walls.forget(i);
        let i = i as u32;
        for list in [&mut self.list.mobile, &mut self.list.frozen] {
            for k in 0..list.len() {
                if list.i[k] == i || list.j[k] == i {
                    list.history[k] = Vector3::zeros();
                }
            }
        }
    }

    /// Writes every sleeper's position and full-step velocity at the present step into the
    /// particle arrays, for the neighbour list, the frames and any reader of the state.
    fn materialize_sleepers(&mut self, s: &Sleepers) {
        for i in s.sleeping() {
            let (x, v) = s.state_of(i, self.step, self.dt, &self.boundary);
            self.particles.pos[i] = x;
            self.particles.vel[i] = v;
        }
    }

    /// The checking mode: fails on the first sleeper within reach (the law's look-ahead) of the
    /// plate, the floor, the side wall or any other sphere at the present step.
    fn check_sleepers(&self, s: &Sleepers) -> Result<(), SimError> {
        let p = &self.particles;
        let lookahead = N::lookahead(self.dt);
        let position = |j: usize| {
            if j < p.first_mobile {
                p.pos[j] + Vector3::new(0.0, 0.0, self.plate.z)
            } else if s.asleep[j] {
                s.state_of(j, self.step, self.dt, &self.boundary).0
            } else {
                p.pos[j]
            }
        };
        for i in s.sleeping() {
            let x = position(i);
            let r = p.radius[i];
            let mut touches: Option<String> = None;
            if r - (x.z - self.plate.z) > -lookahead {
                touches = Some("the plate".into());
            }
            if let Some(height) = self.params.floor_height {
                let feels = self.params.feels_floor[p.species[i] as usize];
                if feels && r - (x.z - self.plate.z - height) > -lookahead {
                    touches = Some("the virtual floor".into());
                }
            }
            if B::HAS_SIDE_WALL && x.x.hypot(x.y) + r - self.boundary.wall_radius() > -lookahead {
                touches = Some("the side wall".into());
            }
            for j in (0..p.len()).filter(|&j| j != i) {
                let d = self.boundary.separation(x - position(j));
                if d.norm() < r + p.radius[j] + lookahead {
                    touches = Some(format!(
                        "{} particle {}",
                        self.species_name(p.species[j]),
                        self.scene_index(j)
                    ));
                }
            }
            if let Some(with) = touches {
                return Err(SimError::MissedContact {
                    step: self.step,
                    time: self.time(),
                    particle: self.scene_index(i),
                    species: self.species_name(p.species[i]),
                    with,
                });
            }
        }
        Ok(())
    }

    /// Closed-form free flight's counts: mobile sphere-steps, those stepped, and wake bounds
    /// computed; None for plain velocity Verlet.
    pub fn free_flight_counts(&self) -> Option<(u64, u64, u64)> {
        self.sleepers
            .as_ref()
            .map(|s| (s.sphere_steps.0, s.sphere_steps.1, s.bounds_computed))
    }

    fn runaway_error(&self) -> SimError {
        let i =
            runaway_particle(&self.particles, self.v_max).unwrap_or(self.particles.first_mobile);
        SimError::Runaway {
            step: self.step,
            time: self.time(),
            particle: self.scene_index(i),
            species: self.species_name(self.particles.species[i]),
            speed: self.particles.vel[i].norm(),
            limit: self.v_max,
        }
    }

    fn overlap_error(&self, fault: forces::OverlapFault) -> SimError {
        let with = match fault.other {
            Some(j) => format!(
                "{} particle {}",
                self.species_name(self.particles.species[j]),
                self.scene_index(j)
            ),
            None => "a wall".to_string(),
        };
        SimError::Overlap {
            step: self.step,
            time: self.time(),
            particle: self.scene_index(fault.particle),
            species: self.species_name(self.particles.species[fault.particle]),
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

    /// Writes the current state into `frame` (scene order, whatever the engine's; frozen
    /// spheres at their moving positions).
    pub fn fill_frame(&self, frame: &mut Frame) {
        let p = &self.particles;
        frame.step = self.step;
        frame.time = self.time();
        frame.positions.clear();
        frame.velocities.clear();
        frame.positions.resize(p.len(), [0.0; 3]);
        frame.velocities.resize(p.len(), [0.0; 3]);
        for (i, &scene) in self.scene_index.iter().enumerate() {
            let (x, v) = if i < p.first_mobile {
                let x = p.pos[i];
                ([x[0], x[1], x[2] + self.plate.z], [0.0, 0.0, self.plate.vz])
            } else {
                (p.pos[i].into(), p.vel[i].into())
            };
            frame.positions[scene as usize] = x;
            frame.velocities[scene as usize] = v;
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
        let mut frame = Frame::empty();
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::normal::{AtStep, Clipped};
    use crate::contact::tangential::{CoulombHistory, ElasticPart};
    use crate::dem::boundary::Periodic;
    use crate::scene::placement;
    use nalgebra::Vector3;

    type PhEngine = Engine<AtStep<Clipped>, CoulombHistory<ElasticPart>, Periodic>;

    impl<N: NormalLaw, T: TangentialLaw, B: Boundary> Engine<N, T, B> {
        /// Renumbers now and then at every build, whatever the particle count and the gain.
        fn renumber_from_now(&mut self) {
            self.renumbering = Some(Renumbering {
                interval: 0.0,
                since: 0.0,
                gain: f64::INFINITY,
                count: 0,
                order: Vec::new(),
                new_of_old: Vec::new(),
            });
            self.renumber_if_closer();
        }
    }

    /// The ph preset with its lower layer placed in a scrambled order (a fixed permutation),
    /// so that the scene order is far from the cell order.
    fn scrambled_ph() -> (ValidScene, Placement) {
        let scene = crate::scene::presets::load("ph")
            .expect("the ph preset exists")
            .validated()
            .expect("the ph preset is valid");
        let mut placement = placement::place(&scene, 0);
        let n = placement.n_lower;
        placement.positions[..n].reverse();
        for k in 0..n / 2 {
            placement.positions.swap(k, (7 * k + 3) % n);
        }
        (scene, placement)
    }

    fn engine(scene: &ValidScene, placement: &Placement) -> PhEngine {
        let crate::scene::Geometry::Periodic { lx, ly } = scene.geometry else {
            unreachable!("ph is periodic")
        };
        Engine::new(scene, placement, Periodic { lx, ly }, [0.0; 2], [lx, ly])
    }

    /// Renumbering moves spheres, wall histories and pair histories together. Two engines
    /// run ph's lattice, scrambled, with friction, for 0.1 s in scene order (bit for bit
    /// alike); then one renumbers, and again at every build. Over the next 1 ms, in scene
    /// order, it follows the other to the rounding of a different summation order and holds
    /// the same pair histories; a lost, misplaced or unsigned history would change the
    /// velocities of its loaded contacts by ~1e-3 m/s. Only over a short span: the zero-gap
    /// lattice amplifies rounding differences by about e per 55 steps, as it would those of
    /// any two summation orders.
    #[test]
    fn renumbered_spheres_follow_the_trajectory_of_the_scene_order() {
        let (scene, placement) = scrambled_ph();
        let mut kept = engine(&scene, &placement);
        let mut renumbered = engine(&scene, &placement);
        assert_eq!(kept.renumberings(), 0, "65 spheres are below the threshold");
        let (before, after) = (scene.steps_for(0.1), scene.steps_for(0.001));
        kept.advance_steps(before).unwrap();
        renumbered.advance_steps(before).unwrap();
        let builds = renumbered.list_builds();
        renumbered.renumber_from_now();
        // The renumbering turned round pairs that carry a history (the sign test).
        let mut new_index = vec![0; renumbered.particles.len()];
        for i in 0..new_index.len() {
            new_index[renumbered.scene_index(i)] = i as u32;
        }
        let old = &kept.list.mobile;
        let turned = (0..old.len())
            .filter(|&k| old.history[k] != Vector3::zeros())
            .filter(|&k| new_index[old.i[k] as usize] > new_index[old.j[k] as usize])
            .count();
        assert!(turned >= 3, "{turned} pairs with a history turned round");
        kept.advance_steps(after).unwrap();
        renumbered.advance_steps(after).unwrap();
        // Once on request, then at every build.
        assert_eq!(
            renumbered.renumberings(),
            1 + renumbered.list_builds() - builds
        );
        let moved = (0..renumbered.particles.len())
            .filter(|&i| renumbered.scene_index(i) != i)
            .count();
        assert!(moved > 32, "only {moved} spheres renumbered");
        let (mut a, mut b) = (Frame::empty(), Frame::empty());
        kept.fill_frame(&mut a);
        renumbered.fill_frame(&mut b);
        let worst = |x: &[[f64; 3]], y: &[[f64; 3]]| {
            x.iter()
                .zip(y)
                .flat_map(|(p, q)| (0..3).map(move |k| (p[k] - q[k]).abs()))
                .fold(0.0, f64::max)
        };
        let (dx, dv) = (
            worst(&a.positions, &b.positions),
            worst(&a.velocities, &b.velocities),
        );
        assert!(
            dx < 1e-14 && dv < 1e-12,
            "positions differ by {dx:e} m, velocities by {dv:e} m/s"
        );
        // Every pair history, found by scene indices; a pair listed the other way round holds
        // the negated history.
        let list = &renumbered.list.mobile;
        let (mut compared, mut flipped) = (0, 0);
        for k in 0..list.len() {
            let (si, sj) = (
                renumbered.scene_index(list.i[k] as usize) as u32,
                renumbered.scene_index(list.j[k] as usize) as u32,
            );
            let (lo, hi, sign) = if si < sj {
                (si, sj, 1.0)
            } else {
                (sj, si, -1.0)
            };
            let old = &kept.list.mobile;
            let m = (0..old.len())
                .find(|&m| old.i[m] == lo && old.j[m] == hi)
                .expect("the same pairs are listed");
            let (h, h_kept) = (list.history[k] * sign, old.history[m]);
            assert!(
                (h - h_kept).norm() <= 1e-6 * h_kept.norm(),
                "pair ({lo}, {hi}): {h:?} against {h_kept:?}"
            );
            if h_kept != Vector3::zeros() {
                compared += 1;
                flipped += usize::from(sign < 0.0);
            }
        }
        assert_eq!(list.len(), kept.list.mobile.len());
        assert!(
            compared >= 1 && flipped >= 1,
            "{compared} histories compared, {flipped} turned"
        );
    }

    /// A renumbering moves every per-particle value with its particle: each array, filled
    /// with values that tell the particles apart, holds at each new index what it held at
    /// that particle's scene index.
    #[test]
    fn a_renumbering_moves_every_value_of_a_particle_with_it() {
        let (scene, placement) = scrambled_ph();
        let mut e = engine(&scene, &placement);
        let tag = |i: usize, k: f64| Vector3::new(i as f64, k, -(i as f64));
        let n = e.particles.len();
        let p = &mut e.particles;
        for i in 0..n {
            (p.vel[i], p.omega[i], p.force[i], p.torque[i]) =
                (tag(i, 1.0), tag(i, 2.0), tag(i, 3.0), tag(i, 4.0));
            (p.inv_mass[i], p.inv_inertia[i], p.radius[i]) =
                (i as f64, 2.0 * i as f64, 3.0 * i as f64);
            p.species[i] = i as u8;
            e.walls.plate[i] = tag(i, 5.0);
            e.walls.side[i] = tag(i, 6.0);
            e.walls.floor[i] = tag(i, 7.0);
        }
        let before = (e.particles.clone(), e.walls.clone());
        e.renumber_from_now();
        let (p, w) = (&e.particles, &e.walls);
        let (q, v) = (&before.0, &before.1);
        for i in 0..n {
            let s = e.scene_index(i);
            assert_eq!(
                (p.pos[i], p.vel[i], p.omega[i], p.force[i], p.torque[i]),
                (q.pos[s], q.vel[s], q.omega[s], q.force[s], q.torque[s])
            );
            assert_eq!(
                (p.radius[i], p.inv_mass[i], p.inv_inertia[i], p.species[i]),
                (q.radius[s], q.inv_mass[s], q.inv_inertia[s], q.species[s])
            );
            assert_eq!(
                (w.plate[i], w.side[i], w.floor[i]),
                (v.plate[s], v.side[s], v.floor[s])
            );
        }
        assert!((0..n).any(|i| e.scene_index(i) != i));
    }

    /// From [`RENUMBER_MIN_MOBILE`] spheres on, the engine keeps a lattice's own row order (as
    /// local as the cell order) and renumbers the same lattice placed in a scrambled order, at
    /// its first build; either way its frames are in scene order. Every sphere stepped: with
    /// closed-form free flight (the default) the engine does not renumber.
    #[test]
    fn a_large_box_is_renumbered_only_when_its_order_is_far_from_local() {
        let mut scene = crate::scene::presets::ph_hexagonal_box(46);
        scene.time.free_flight = Some(crate::scene::FreeFlight::Stepped);
        let scene = scene.validated().expect("a 46 x 46 box of ph is valid");
        let mut placement = placement::place(&scene, 0);
        assert!(placement.positions.len() >= RENUMBER_MIN_MOBILE);
        let lattice = engine(&scene, &placement);
        assert_eq!(lattice.renumberings(), 0);
        let n = placement.n_lower;
        for k in 0..n / 2 {
            placement.positions.swap(k, (7919 * k + 3) % n);
        }
        let scrambled = engine(&scene, &placement);
        assert_eq!(scrambled.renumberings(), 1);
        let mut frame = Frame::empty();
        scrambled.fill_frame(&mut frame);
        assert_eq!(frame.positions, placement.positions);
    }

    /// After a renumbering the mobile spheres sit in cell order: each one's grid cell is at
    /// least its predecessor's.
    #[test]
    fn a_renumbering_puts_the_spheres_in_cell_order() {
        let (scene, placement) = scrambled_ph();
        let mut e = engine(&scene, &placement);
        e.renumber_from_now();
        let mut order = Vec::new();
        e.list.cell_order(&e.particles, &mut order);
        let identity: Vec<u32> = e.particles.mobile().map(|i| i as u32).collect();
        assert_eq!(order, identity);
    }
}
