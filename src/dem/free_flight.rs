//! Free flight in closed form: a sphere that touches nothing, and provably cannot touch
//! anything before its *wake step*, is left on its arc and not stepped.
//!
//! Under the constant gravity of the lab frame, velocity Verlet is exact for a free sphere:
//! from its state (x_a, v_a) at step s_a, at step s (tau = (s - s_a) dt)
//!
//!   x(s) = x_a + v_a tau + g tau^2 / 2,   v(s) = v_a + g tau,   w(s) = w_a,
//!
//! which is what plain Verlet's steps give in exact arithmetic. Only the spheres that are in
//! contact, or could be before their wake step, are stepped, on plain Verlet's time grid; so
//! the scheme is plain Verlet but for rounding.
//!
//! **Wake steps are conservative.** The first time tau* at which a sleeping sphere could come
//! within reach of something (r_i + r_j + the law's look-ahead, plus [`MARGIN_PER_DIAMETER`])
//! is bounded from below, partner by partner:
//! - the plate and the virtual floor: the gap f(tau) = z(tau) - r - z_p(t + tau) - offset is a
//!   parabola minus a sinusoid with |f''| <= g + A w^2 = M, so f(tau_k + h) >= f_k + f'_k h -
//!   M h^2 / 2; marching from root to root of that bound never passes the first zero of f
//!   ([`surface_time`]);
//! - the side wall: the horizontal motion is a straight line, |p + u tau| = R - r (a quadratic);
//! - another sleeping sphere: both fall under the same gravity, so their separation moves on a
//!   straight line, |d + w tau| = C (a quadratic, [`linear_time`]);
//! - a stepped sphere: it is measured against a free arc of its own (its *anchor*, gravity only,
//!   [`Sleepers::stepped_arc`]), and its half-step velocity may leave that arc's by at most
//!   [`Sleepers::deviation_bound`] beta, checked at every step. Gravity then cancels between
//!   the two arcs: with d the separation from the anchor arc's position, u the velocities'
//!   difference and delta the present deviation, a contact needs |d + u tau| <= C + |delta| +
//!   beta tau ([`receding_time`], a quadratic), so a sphere moving away from a stepped one
//!   sleeps long however fast that one moves, as long as it moves freely;
//! - the frozen layer: its speed is at most the plate's A w, so the gap closes no faster than
//!   |v_i| + A w + g tau ([`bounded_time`]).
//!
//! The wake step is the last whole step before tau*, less one. Whatever would break an
//! assumption recomputes the wake steps that rest on it, at the step it happens and before
//! that step's forces: a stepped sphere off its anchor arc by more than beta (it is anchored
//! again, beta doubled, and its sleeping partners bounded again), a sphere
//! waking or falling asleep (its sleeping partners), a neighbour-list build (the sleepers that
//! gained a partner). Pairs that are not listed cannot touch before the next build, which
//! counts the sleepers' speeds in its travel bound.
//!
//! Spheres that could sleep are put to sleep together, each bounded against the others' arcs
//! until none drops out ([`super::engine::Engine`]'s `put_free_spheres_to_sleep`): two free
//! spheres close together would otherwise keep each other awake through their speed bounds.

use super::boundary::Boundary;
use super::neighbours::NeighbourList;
use super::state::Particles;
use super::walls::{PlateClock, PlateDrive};
use nalgebra::Vector3;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The reach added to every contact distance of a wake-time bound, in lower-sphere diameters:
/// far above the rounding of the closed forms (~1e-16 relative), far below any gap that
/// matters (3 nm for d = 3.2 mm).
pub const MARGIN_PER_DIAMETER: f64 = 1e-6;

/// A sphere is put to sleep only when it could stay asleep for at least this many steps; a
/// shorter sleep costs more in bookkeeping than the steps it saves.
pub const MIN_SLEEP_STEPS: u64 = 16;

/// The least deviation bound of a stepped sphere ([`Sleepers::deviation_bound`]) as a fraction
/// of the plate's peak speed A w: small enough that a freely moving neighbour costs a sleeper
/// little (1 um over a sleep of 0.1 s at s46's A w = 0.063 m/s ... a sleep is rarely longer
/// than a few ms), large against the rounding of a free stepped sphere's velocity (~1e-13
/// m/s over 1e6 steps).
pub const DEVIATION_FLOOR_PER_PLATE_SPEED: f64 = 0.01;

/// The gate's window (steps): the scheme's use is judged over each.
pub const GATE_WINDOW_STEPS: u64 = 4096;

/// A window in which more than this fraction of the sphere-steps were stepped pauses the
/// scheme: where nearly every sphere is in contact or within reach (a close-packed layer),
/// its bookkeeping costs more than its sleeps save. A compromise between scenes whose
/// windows straddle it (docs/performance.md has the measurements).
pub const PAUSE_ABOVE_STEPPED: f64 = 0.5;

/// The first pause (windows); it doubles while the scheme keeps failing.
pub const FIRST_PAUSE_WINDOWS: u64 = 8;

/// The longest pause (windows).
pub const MAX_PAUSE_WINDOWS: u64 = 256;

/// Whether the scheme runs or pauses, window by window ([`GATE_WINDOW_STEPS`]).
#[derive(Debug, Clone, Copy)]
pub struct Gate {
    /// Steps left in the present window.
    pub window_left: u64,
    /// Windows left in the present pause (0: the scheme runs).
    pub paused_windows: u64,
    /// The next pause's length (windows).
    pub pause: u64,
    /// [`Sleepers::sphere_steps`] at the start of the present window.
    pub counted: (u64, u64),
}

/// After a failed attempt, a stepped sphere is tried again this many steps later.
pub const RETRY_STEPS: u64 = 8;

/// The longest sleep bounded in one go (s); a sphere whose bound is longer wakes then and is
/// put to sleep again.
pub const HORIZON: f64 = 1.0;

/// The most steps of the march of [`surface_time`]; reached only near a grazing approach, where
/// it returns the time reached so far (conservative).
const MAX_MARCH: usize = 64;

/// A sleeping sphere's arc: its position and full-step velocity at its anchor step.
#[derive(Debug, Clone, Copy, Default)]
pub struct ArcStart {
    /// Anchor step.
    pub step: u64,
    /// Position at the anchor step (m), in the primary cell.
    pub pos: Vector3<f64>,
    /// Velocity at the anchor step (m/s).
    pub vel: Vector3<f64>,
}

impl ArcStart {
    /// Position (m, unwrapped) and velocity (m/s) at `step`, under gravity `-g` along z.
    #[inline]
    pub fn at(&self, step: u64, dt: f64, g: f64) -> (Vector3<f64>, Vector3<f64>) {
        let tau = (step - self.step) as f64 * dt;
        let fall = Vector3::new(0.0, 0.0, -g * tau);
        (
            self.pos + self.vel * tau + fall * (0.5 * tau),
            self.vel + fall,
        )
    }
}

/// What a wake bound needs of the scene besides the particles.
#[derive(Debug, Clone, Copy)]
pub struct Surroundings<'a, B: Boundary> {
    /// The horizontal boundary.
    pub boundary: &'a B,
    /// The plate drive (lab frame).
    pub drive: &'a PlateDrive,
    /// The normal law's look-ahead plus the margin (m).
    pub reach: f64,
    /// The virtual floor's height above the plate (m), if enabled.
    pub floor: Option<f64>,
    /// Whether each species feels the virtual floor.
    pub feels_floor: &'a [bool],
    /// Time step (s).
    pub dt: f64,
}

/// The bookkeeping of the closed-form scheme: who sleeps, on which arc, until when.
#[derive(Debug, Clone)]
pub struct Sleepers {
    /// Whether each particle sleeps (frozen particles never do).
    pub asleep: Vec<bool>,
    /// Each sleeper's arc.
    pub arc: Vec<ArcStart>,
    generation: Vec<u32>,
    queue: BinaryHeap<Reverse<(u64, u32, u32)>>,
    retry_at: Vec<u64>,
    retry_wait: Vec<u64>,
    /// Each sleeper's speed bound until its wake step (m/s).
    top_speed: Vec<f64>,
    /// The stepped mobile particles, ascending.
    pub awake: Vec<u32>,
    /// Set when `awake` changed since the pair subsets were made.
    pub awake_changed: bool,
    /// Listed mobile pairs (indices into the list) whose spheres are both stepped.
    pub mobile_pairs: Vec<u32>,
    /// Listed mobile-frozen pairs whose mobile sphere is stepped.
    pub frozen_pairs: Vec<u32>,
    partner_start: Vec<u32>,
    partners: Vec<u32>,
    /// Each stepped sphere's anchor: the free arc (gravity only) its motion is measured
    /// against, from the step it was last anchored (its position and full-step velocity
    /// there, as a free sphere would have it).
    pub stepped_arc: Vec<ArcStart>,
    /// Each stepped sphere's deviation bound beta (m/s): the most by which its half-step
    /// velocity may differ from its anchor arc's, which its sleeping partners' wake steps
    /// assume; checked at every step ([`Sleepers::off_their_arcs`]).
    pub deviation_bound: Vec<f64>,
    /// The least deviation bound (m/s): [`DEVIATION_FLOOR_PER_PLATE_SPEED`] A w.
    pub deviation_floor: f64,
    /// Bound on every sleeper's speed until its wake step (m/s), for the list's travel.
    pub sleeper_speed: f64,
    /// g (m/s^2).
    pub gravity: f64,
    /// Time step (s).
    pub dt: f64,
    /// Also check every sleeper at every step (the tests' checking mode).
    pub checked: bool,
    /// The plate's phase, advanced a step at a time.
    pub clock: PlateClock,
    /// Whether the scheme runs or pauses.
    pub gate: Gate,
    /// Sphere-steps of mobile spheres, and those stepped (not in closed form).
    pub sphere_steps: (u64, u64),
    /// Wake bounds computed.
    pub bounds_computed: u64,
}

impl Sleepers {
    /// Everyone awake, each stepped sphere anchored at its state in `p` (full-step velocities)
    /// at step `step`, with the least deviation bound.
    pub fn new(p: &Particles, step: u64, drive: &PlateDrive, dt: f64, checked: bool) -> Sleepers {
        let (n, first_mobile) = (p.len(), p.first_mobile);
        let deviation_floor = DEVIATION_FLOOR_PER_PLATE_SPEED * drive.amplitude * drive.omega;
        let stepped_arc = (0..n)
            .map(|i| ArcStart {
                step,
                pos: p.pos[i],
                vel: p.vel[i],
            })
            .collect();
        Sleepers {
            asleep: vec![false; n],
            arc: vec![ArcStart::default(); n],
            generation: vec![0; n],
            queue: BinaryHeap::new(),
            retry_at: vec![0; n],
            retry_wait: vec![0; n],
            top_speed: vec![0.0; n],
            awake: (first_mobile as u32..n as u32).collect(),
            awake_changed: true,
            mobile_pairs: Vec::new(),
            frozen_pairs: Vec::new(),
            partner_start: Vec::new(),
            partners: Vec::new(),
            stepped_arc,
            deviation_bound: vec![deviation_floor; n],
            deviation_floor,
            sleeper_speed: 0.0,
            gravity: drive.gravity,
            dt,
            checked,
            clock: PlateClock::new(drive, step, dt),
            gate: Gate {
                window_left: GATE_WINDOW_STEPS,
                paused_windows: 0,
                pause: FIRST_PAUSE_WINDOWS,
                counted: (0, 0),
            },
            sphere_steps: (0, 0),
            bounds_computed: 0,
        }
    }

    /// [`Sleepers::index_partners`], and into `changed` the sleepers that gained a partner
    /// (whose wake steps were bounded without it).
    pub fn reindex_partners(&mut self, list: &NeighbourList, n: usize, changed: &mut Vec<u32>) {
        let old_start = std::mem::take(&mut self.partner_start);
        let old = std::mem::take(&mut self.partners);
        self.index_partners(list, n);
        changed.clear();
        for i in self.sleeping() {
            let before = &old[old_start[i] as usize..old_start[i + 1] as usize];
            if self.partners_of(i).iter().any(|j| !before.contains(j)) {
                changed.push(i as u32);
            }
        }
    }

    /// The listed partners of every mobile particle (both lists), from the list just built.
    pub fn index_partners(&mut self, list: &NeighbourList, n: usize) {
        let mut count = vec![0u32; n + 1];
        for (&i, &j) in list.mobile.i.iter().zip(&list.mobile.j) {
            count[i as usize] += 1;
            count[j as usize] += 1;
        }
        for &i in &list.frozen.i {
            count[i as usize] += 1;
        }
        self.partner_start.clear();
        let mut at = 0u32;
        for c in &count {
            self.partner_start.push(at);
            at += c;
        }
        self.partners.clear();
        self.partners.resize(at as usize, 0);
        let mut next = self.partner_start.clone();
        let mut put = |a: u32, b: u32| {
            self.partners[next[a as usize] as usize] = b;
            next[a as usize] += 1;
        };
        for (&i, &j) in list.mobile.i.iter().zip(&list.mobile.j) {
            put(i, j);
            put(j, i);
        }
        for (&i, &j) in list.frozen.i.iter().zip(&list.frozen.j) {
            put(i, j);
        }
    }

    /// The listed partners of particle `i`.
    pub fn partners_of(&self, i: usize) -> &[u32] {
        &self.partners[self.partner_start[i] as usize..self.partner_start[i + 1] as usize]
    }

    /// Remakes the pair subsets the force loop runs over: the listed pairs whose spheres are
    /// stepped.
    pub fn select_pairs(&mut self, list: &NeighbourList) {
        self.mobile_pairs.clear();
        self.frozen_pairs.clear();
        let asleep = &self.asleep;
        for (k, (&i, &j)) in list.mobile.i.iter().zip(&list.mobile.j).enumerate() {
            if !asleep[i as usize] && !asleep[j as usize] {
                self.mobile_pairs.push(k as u32);
            }
        }
        for (k, &i) in list.frozen.i.iter().enumerate() {
            if !asleep[i as usize] {
                self.frozen_pairs.push(k as u32);
            }
        }
        self.awake_changed = false;
    }

    /// Schedules sleeper `i` to wake at `wake` (a step), superseding any earlier schedule.
    fn schedule(&mut self, i: usize, wake: u64) {
        self.generation[i] = self.generation[i].wrapping_add(1);
        self.queue
            .push(Reverse((wake, i as u32, self.generation[i])));
    }

    /// The next sleeper due at or before `step`, removed from the schedule; stale entries are
    /// dropped.
    pub fn pop_due(&mut self, step: u64) -> Option<usize> {
        while let Some(&Reverse((wake, i, generation))) = self.queue.peek() {
            if wake > step {
                return None;
            }
            self.queue.pop();
            if self.asleep[i as usize] && self.generation[i as usize] == generation {
                return Some(i as usize);
            }
        }
        None
    }

    /// The earliest scheduled wake step (perhaps of a superseded schedule: never later than
    /// the first real one).
    pub fn next_wake(&self) -> Option<u64> {
        self.queue.peek().map(|&Reverse((wake, _, _))| wake)
    }

    /// Anchors stepped sphere `i` at `step` on the free arc through (x, v), a full-step
    /// velocity.
    pub fn anchor(&mut self, i: usize, step: u64, (x, v): (Vector3<f64>, Vector3<f64>)) {
        self.stepped_arc[i] = ArcStart {
            step,
            pos: x,
            vel: v,
        };
    }

    /// The stepped spheres whose half-step velocities `vel` (those of step - 1/2: after a
    /// drift to `step`) leave their anchor arcs' by more than their deviation bounds. Each is
    /// anchored again at `step` (at `pos`, its velocity lifted to the full step by `lift`,
    /// g dt / 2 along z) with its bound doubled (at least twice the deviation); their
    /// sleeping partners' wake steps must be bounded again.
    pub fn off_their_arcs(
        &mut self,
        (pos, vel): (&[Vector3<f64>], &[Vector3<f64>]),
        step: u64,
        lift: Vector3<f64>,
        out: &mut Vec<u32>,
    ) {
        out.clear();
        let g = Vector3::new(0.0, 0.0, -self.gravity);
        for &i in &self.awake {
            let arc = &self.stepped_arc[i as usize];
            let tau = ((step - arc.step) as f64 - 0.5) * self.dt;
            let off = vel[i as usize] - (arc.vel + g * tau);
            let b = self.deviation_bound[i as usize];
            if off.norm_squared() > b * b {
                out.push(i);
            }
        }
        for &i in out.iter() {
            let i = i as usize;
            let arc = &self.stepped_arc[i];
            let tau = ((step - arc.step) as f64 - 0.5) * self.dt;
            let off = (vel[i] - (arc.vel + g * tau)).norm();
            self.deviation_bound[i] = 2.0 * self.deviation_bound[i].max(off);
            self.anchor(i, step, (pos[i], vel[i] + lift));
        }
    }

    /// Lowers every stepped sphere's deviation bound to the floor (safe without bounding
    /// anything again: a lower bound is only checked more strictly).
    pub fn lower_deviation_bounds(&mut self) {
        for &i in &self.awake {
            self.deviation_bound[i as usize] = self.deviation_floor;
        }
    }

    /// Whether stepped sphere `i` is due for an attempt to put it to sleep at `step`.
    pub fn may_try(&self, i: usize, step: u64) -> bool {
        self.retry_at[i] <= step
    }

    /// Notes a failed attempt on `i` at `step`: the next one waits twice as long as the last
    /// wait, from [`RETRY_STEPS`] up to 8 times that.
    pub fn tried(&mut self, i: usize, step: u64) {
        self.retry_wait[i] = (2 * self.retry_wait[i]).clamp(RETRY_STEPS, 8 * RETRY_STEPS);
        self.retry_at[i] = step + self.retry_wait[i];
    }

    /// Resets the retries of `i`, which just woke, so that the first try comes soon.
    fn reset_retries(&mut self, i: usize, step: u64) {
        self.retry_wait[i] = 0;
        self.retry_at[i] = step + RETRY_STEPS;
    }

    /// Position (in the primary cell) and velocity of sleeper `i` at `step`.
    pub fn state_of<B: Boundary>(
        &self,
        i: usize,
        step: u64,
        dt: f64,
        boundary: &B,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (mut x, v) = self.arc[i].at(step, dt, self.gravity);
        boundary.wrap_far(&mut x);
        (x, v)
    }

    /// The position at `step` of particle `j` as a partner sees it: a sleeper on its arc, a
    /// stepped sphere where it is, a frozen one where the plate has taken it.
    fn partner_pos<B: Boundary>(
        &self,
        p: &Particles,
        j: usize,
        step: u64,
        at: &Surroundings<B>,
    ) -> Vector3<f64> {
        if j < p.first_mobile {
            let z = at.drive.lab_height(step as f64 * at.dt);
            p.pos[j] + Vector3::new(0.0, 0.0, z)
        } else if self.asleep[j] {
            self.state_of(j, step, at.dt, at.boundary).0
        } else {
            p.pos[j]
        }
    }

    /// A lower bound (s from `step`) on the first time sphere `i`, at `x` with velocity `v` on
    /// its arc, could come within reach of anything: the plate, the floor, the side wall or a
    /// listed partner. 0 if it is within reach now; at most [`HORIZON`].
    pub fn first_contact_bound<B: Boundary>(
        &mut self,
        p: &Particles,
        i: usize,
        (x, v): (Vector3<f64>, Vector3<f64>),
        step: u64,
        at: &Surroundings<B>,
    ) -> f64 {
        self.bounds_computed += 1;
        let r = p.radius[i];
        let t_now = step as f64 * at.dt;
        let (g, reach) = (self.gravity, at.reach);
        let mut bound = HORIZON;
        if B::HAS_SIDE_WALL {
            let clear = at.boundary.wall_radius() - r - reach;
            bound = bound.min(wall_time([x.x, x.y], [v.x, v.y], clear));
        }
        let speed = v.norm();
        for &j in self.partners_of(i) {
            if bound == 0.0 {
                break;
            }
            let j = j as usize;
            let d = at.boundary.separation(x - self.partner_pos(p, j, step, at));
            let contact = r + p.radius[j] + reach;
            let t = if j < p.first_mobile {
                let plate_speed = at.drive.amplitude * at.drive.omega;
                bounded_time(d.norm() - contact, speed + plate_speed, g)
            } else if self.asleep[j] {
                let (_, vj) = self.arc[j].at(step, at.dt, g);
                linear_time(d, v - vj, contact)
            } else {
                let (xa, va) = self.stepped_arc[j].at(step, at.dt, g);
                let off = at.boundary.separation(p.pos[j] - xa).norm();
                let d = at.boundary.separation(x - xa);
                receding_time(d, v - va, contact + off, self.deviation_bound[j])
            };
            bound = bound.min(t);
        }
        // The plate and the floor last: their march, the costly part, stops at the bound so
        // far.
        if bound > 0.0 {
            bound = surface_time(x.z - r - reach, v.z, t_now, at.drive, (g, at.dt), bound);
        }
        let feels_floor = at.feels_floor[p.species[i] as usize];
        if let (Some(height), true, true) = (at.floor, feels_floor, bound > 0.0) {
            let h0 = x.z - r - reach - height;
            bound = surface_time(h0, v.z, t_now, at.drive, (g, at.dt), bound);
        }
        bound
    }

    /// The wake step of a sphere at `step` whose first contact is at least `bound` s away.
    pub fn wake_step(step: u64, bound: f64, dt: f64) -> u64 {
        let whole = (bound / dt).floor();
        if whole < 2.0 {
            return step;
        }
        step + whole as u64 - 1
    }

    /// Takes stepped sphere `i` for asleep on the arc (x, v) from `step` while the spheres
    /// that may fall asleep together are bounded ([`Sleepers::put_to_sleep`] or
    /// [`Sleepers::keep_awake`] then settles it).
    pub fn suppose_asleep(&mut self, i: usize, step: u64, (x, v): (Vector3<f64>, Vector3<f64>)) {
        self.asleep[i] = true;
        self.arc[i] = ArcStart {
            step,
            pos: x,
            vel: v,
        };
    }

    /// Undoes [`Sleepers::suppose_asleep`] for a sphere that cannot sleep.
    pub fn keep_awake(&mut self, i: usize) {
        self.asleep[i] = false;
    }

    /// Puts stepped sphere `i` to sleep on the arc (x, v) from `step` until `wake`.
    pub fn put_to_sleep(
        &mut self,
        i: usize,
        step: u64,
        (x, v): (Vector3<f64>, Vector3<f64>),
        wake: u64,
    ) {
        self.asleep[i] = true;
        self.arc[i] = ArcStart {
            step,
            pos: x,
            vel: v,
        };
        self.note_sleeper_speed(i, v, step, wake);
        let k = self
            .awake
            .binary_search(&(i as u32))
            .expect("a stepped sphere is listed awake");
        self.awake.remove(k);
        self.awake_changed = true;
        self.schedule(i, wake);
    }

    /// (Re)schedules sleeper `i`, whose state at `step` is (x, v), for `wake`.
    pub fn reschedule(&mut self, i: usize, step: u64, v: Vector3<f64>, wake: u64) {
        self.note_sleeper_speed(i, v, step, wake);
        self.schedule(i, wake);
    }

    /// Raises the sleepers' speed bound to what a sleeper at speed |v| at `step` can reach by
    /// `wake`: |v| + g (wake - step) dt.
    fn note_sleeper_speed(&mut self, i: usize, v: Vector3<f64>, step: u64, wake: u64) {
        let reach = v.norm() + self.gravity * (wake - step) as f64 * self.dt;
        self.top_speed[i] = reach;
        self.sleeper_speed = self.sleeper_speed.max(reach);
    }

    /// Recomputes [`Sleepers::sleeper_speed`] from the sleepers there are now (at a list build,
    /// from which the list's travel is counted afresh).
    pub fn refresh_sleeper_speed(&mut self) {
        self.sleeper_speed = self
            .sleeping()
            .map(|i| self.top_speed[i])
            .fold(0.0, f64::max);
    }

    /// Wakes sleeper `i` at `step` in state (x, v) (its arc's, full-step velocity): removes it
    /// from the sleepers, lists it as stepped and anchors it there with the least deviation
    /// bound.
    pub fn wake(&mut self, i: usize, step: u64, (x, v): (Vector3<f64>, Vector3<f64>)) {
        self.asleep[i] = false;
        self.anchor(i, step, (x, v));
        self.deviation_bound[i] = self.deviation_floor;
        self.reset_retries(i, step);
        self.generation[i] = self.generation[i].wrapping_add(1);
        let k = self
            .awake
            .binary_search(&(i as u32))
            .expect_err("a sleeper is not listed awake");
        self.awake.insert(k, i as u32);
        self.awake_changed = true;
    }

    /// The sleepers, ascending.
    pub fn sleeping(&self) -> impl Iterator<Item = usize> + '_ {
        self.asleep
            .iter()
            .enumerate()
            .filter(|(_, &s)| s)
            .map(|(i, _)| i)
    }
}

/// A lower bound (s) on the first tau >= 0 at which a body whose lowest point is `h0` (m)
/// above the reach of a surface moving with the plate (z_p = A sin(w t + phi), the offset
/// folded into h0), rising at `vz` (m/s) under gravity `g` (m/s^2), meets it; `t` (s) is the
/// present time. March: at each tau_k, the gap f and its rate f' bound f from below by
/// f + f' h - M h^2 / 2 (M = g + A w^2 >= |f''|), whose positive root is a safe step; the
/// march stops within a step of `dt` (s) of the first zero, or at `limit` (s), which it
/// returns if the surface cannot be met before.
pub fn surface_time(
    h0: f64,
    vz: f64,
    t: f64,
    drive: &PlateDrive,
    (g, dt): (f64, f64),
    limit: f64,
) -> f64 {
    let (a, w, phi) = (drive.amplitude, drive.omega, drive.phase);
    let m = g + a * w * w;
    // Above the plate's highest point A the gap is a parabola's: start where it comes down to A.
    let mut tau = bounded_fall(h0 - a, vz, g);
    if tau >= limit {
        return limit;
    }
    for _ in 0..MAX_MARCH {
        let (s, c) = (w * (t + tau) + phi).sin_cos();
        let f = h0 + vz * tau - 0.5 * g * tau * tau - a * s;
        if f <= 0.0 {
            return tau;
        }
        let rate = vz - g * tau - a * w * c;
        // The positive root of f + rate h - m h^2 / 2, written without cancellation.
        let disc = (rate * rate + 2.0 * m * f).sqrt();
        let step = if rate > 0.0 {
            (rate + disc) / m
        } else {
            2.0 * f / (disc - rate)
        };
        tau += step;
        if step < dt || tau >= limit {
            return tau.min(limit);
        }
    }
    tau.min(limit)
}

/// The first tau >= 0 (s) at which a height `h` (m) above a level, rising at `vz` (m/s) under
/// gravity `g` (m/s^2), comes down to it: the positive root of h + vz tau - g tau^2 / 2; 0 if
/// it is not above.
fn bounded_fall(h: f64, vz: f64, g: f64) -> f64 {
    if h <= 0.0 {
        return 0.0;
    }
    let disc = (vz * vz + 2.0 * g * h).sqrt();
    if vz > 0.0 {
        (vz + disc) / g
    } else {
        2.0 * h / (disc - vz)
    }
}

/// The first tau >= 0 (s) at which |p + u tau| reaches `clear` (m) for a horizontal position
/// `p` (m) inside it moving at `u` (m/s): a circular wall; 0 if p is not inside.
pub fn wall_time(p: [f64; 2], u: [f64; 2], clear: f64) -> f64 {
    let inside = clear * clear - (p[0] * p[0] + p[1] * p[1]);
    if clear <= 0.0 || inside <= 0.0 {
        return 0.0;
    }
    let a = u[0] * u[0] + u[1] * u[1];
    if a == 0.0 {
        return f64::INFINITY;
    }
    let b = p[0] * u[0] + p[1] * u[1];
    // The positive root of a tau^2 + 2 b tau - inside = 0.
    let disc = (b * b + a * inside).sqrt();
    if b >= 0.0 {
        inside / (b + disc)
    } else {
        (disc - b) / a
    }
}

/// The first tau >= 0 (s) at which |d + w tau| falls to `contact` (m), for a separation `d`
/// (m) changing at the constant `w` (m/s); 0 if already within, infinite if never.
pub fn linear_time(d: Vector3<f64>, w: Vector3<f64>, contact: f64) -> f64 {
    let excess = d.norm_squared() - contact * contact;
    if excess <= 0.0 {
        return 0.0;
    }
    let b = d.dot(&w);
    if b >= 0.0 {
        return f64::INFINITY;
    }
    let disc = b * b - w.norm_squared() * excess;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    excess / (disc.sqrt() - b)
}

/// The first tau >= 0 (s) at which |d + u tau| can fall to `contact` + `spread` tau: when a
/// body at separation `d` (m) from a point moving at the constant relative velocity `u` (m/s)
/// may come within `contact` (m) of a partner that strays from that point by at most
/// `spread` (m/s) times tau. 0 if already within, infinite if never. The smallest root of
/// (|u|^2 - s^2) tau^2 + 2 (d.u - C s) tau + |d|^2 - C^2 = 0.
pub fn receding_time(d: Vector3<f64>, u: Vector3<f64>, contact: f64, spread: f64) -> f64 {
    let excess = d.norm_squared() - contact * contact;
    if excess <= 0.0 {
        return 0.0;
    }
    let a = u.norm_squared() - spread * spread;
    let b = d.dot(&u) - contact * spread;
    let disc = b * b - a * excess;
    if a > 0.0 && (b >= 0.0 || disc < 0.0) {
        return f64::INFINITY;
    }
    // a <= 0: one root is positive (the product of the roots is excess / a < 0), or the
    // equation is linear; a > 0 and b < 0: the smaller root. Both are excess / (sqrt - b).
    let denominator = disc.max(0.0).sqrt() - b;
    if denominator <= 0.0 {
        return f64::INFINITY;
    }
    excess / denominator
}

/// A lower bound (s) on the time a gap `gap` (m) takes to close when one side moves at speed
/// at most `speed` + g tau (m/s) and the other at most its share of `speed`: the positive root
/// of g tau^2 / 2 + speed tau = gap; 0 if there is no gap.
pub fn bounded_time(gap: f64, speed: f64, g: f64) -> f64 {
    if gap <= 0.0 {
        return 0.0;
    }
    2.0 * gap / (speed + (speed * speed + 2.0 * g * gap).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Frame;
    use proptest::prelude::*;

    fn drive() -> PlateDrive {
        PlateDrive {
            amplitude: 1.4344e-4,
            omega: 2.0 * std::f64::consts::PI * 70.0,
            phase: 0.0,
            gravity: 9.81,
            frame: Frame::Lab,
        }
    }

    proptest! {
        /// The plate bound never passes the first contact: the gap, sampled finely up to the
        /// bound, stays positive.
        #[test]
        fn the_surface_bound_never_passes_the_first_contact(
            h0 in 1e-7f64..3e-3, vz in -0.3f64..0.3, t in 0.0f64..0.1,
        ) {
            let d = drive();
            let bound = surface_time(h0, vz, t, &d, (d.gravity, 8e-7), HORIZON);
            // Sampled over [0, bound): a bound of 0 claims nothing.
            let samples = if bound > 0.0 { 4000 } else { 0 };
            for k in 0..samples {
                let tau = bound * k as f64 / samples as f64;
                let f = h0 + vz * tau - 0.5 * d.gravity * tau * tau
                    - d.amplitude * (d.omega * (t + tau) + d.phase).sin();
                prop_assert!(f > -1e-15, "gap {f:e} at {tau:e} s before the bound {bound:e} s");
            }
        }

        /// A partner straying at most `spread` tau from a point on a straight line comes no
        /// closer than the contact before the receding bound, and at it can.
        #[test]
        fn the_receding_bound_is_the_first_time_a_straying_partner_can_touch(
            d in prop::array::uniform3(-5e-3f64..5e-3), u in prop::array::uniform3(-0.3f64..0.3),
            spread in 0.0f64..0.3,
        ) {
            let (d, u) = (Vector3::from(d), Vector3::from(u));
            let contact = 3.2e-3;
            let t = receding_time(d, u, contact, spread);
            // The partner strays towards the body at full speed: the closest it can be.
            let gap = |tau: f64| (d + u * tau).norm() - spread * tau - contact;
            if d.norm() <= contact {
                prop_assert_eq!(t, 0.0);
            } else if t.is_finite() {
                prop_assert!(gap(t).abs() < 1e-9, "gap {:e} at the bound", gap(t));
                for k in 0..100 {
                    prop_assert!(gap(t * k as f64 / 100.0) >= -contact * 1e-12);
                }
            } else {
                for k in 0..100 {
                    prop_assert!(gap(k as f64 * 1e-3) > -contact * 1e-12);
                }
            }
            // A partner that cannot stray gives the straight-line bound.
            if spread == 0.0 {
                prop_assert_eq!(t, linear_time(d, u, contact));
            }
        }

        /// Two straight lines meet no earlier than the linear bound, and at it they touch.
        #[test]
        fn the_linear_bound_is_the_first_touch(
            d in prop::array::uniform3(-5e-3f64..5e-3), w in prop::array::uniform3(-0.3f64..0.3),
        ) {
            let (d, w) = (Vector3::from(d), Vector3::from(w));
            let contact = 3.2e-3;
            let t = linear_time(d, w, contact);
            if d.norm() <= contact {
                prop_assert_eq!(t, 0.0);
            } else if t.is_finite() {
                prop_assert!(((d + w * t).norm() - contact).abs() < 1e-9);
                for k in 0..100 {
                    let tau = t * k as f64 / 100.0;
                    prop_assert!((d + w * tau).norm() >= contact * (1.0 - 1e-12));
                }
            } else {
                for k in 0..100 {
                    let tau = k as f64 * 1e-3;
                    prop_assert!((d + w * tau).norm() > contact * (1.0 - 1e-12));
                }
            }
        }

        /// A point inside a circle reaches it no earlier than the wall bound.
        #[test]
        fn the_wall_bound_is_the_first_touch(
            p in prop::array::uniform2(-8e-3f64..8e-3), u in prop::array::uniform2(-0.3f64..0.3),
        ) {
            let clear = 1.1e-2;
            let t = wall_time(p, u, clear);
            let at = |tau: f64| ((p[0] + u[0] * tau).powi(2) + (p[1] + u[1] * tau).powi(2)).sqrt();
            prop_assert!(t.is_finite() || u == [0.0, 0.0]);
            if t.is_finite() && t > 0.0 {
                prop_assert!((at(t) - clear).abs() < 1e-9);
                for k in 0..100 {
                    prop_assert!(at(t * k as f64 / 100.0) <= clear * (1.0 + 1e-12));
                }
            }
        }

        /// A gap closed at the bounded speed and gravity is closed exactly at the bound.
        #[test]
        fn the_bounded_time_closes_the_gap_exactly(gap in 1e-9f64..1e-2, speed in 0.0f64..1.0) {
            let g = 9.81;
            let t = bounded_time(gap, speed, g);
            prop_assert!((speed * t + 0.5 * g * t * t - gap).abs() <= 1e-9 * gap.max(1e-12));
        }
    }

    #[test]
    fn a_wake_step_is_the_last_whole_step_before_the_bound_less_one() {
        assert_eq!(Sleepers::wake_step(100, 10.5e-6, 1e-6), 109);
        assert_eq!(Sleepers::wake_step(100, 1.5e-6, 1e-6), 100);
        assert_eq!(Sleepers::wake_step(100, 0.0, 1e-6), 100);
    }
}
