//! The rigid dimer: two equal solid spheres held at a fixed separation, an axisymmetric rigid
//! body, and its time step (issue 32; the physics and the numerics are in `docs/dimers.md`,
//! sections 3.1, 3.3 and 3.4).
//!
//! **Mass properties.** Spheres of mass m and radius r at X -+ (s/2) e3 on the unit axis e3:
//!
//! ```text
//! M = 2 m,   I_axial = 2 (2/5) m r^2,   I_perp = 2 [(2/5) m r^2 + m (s/2)^2]
//! ```
//!
//! **State**: centre of mass X (m), velocity V (m/s), axis e3 (unit) and angular momentum L
//! (kg m^2/s, lab frame). The spheres and the axis are symmetric about e3, so a turn about e3
//! changes no geometry and no quaternion is needed; the angular velocity is
//!
//! ```text
//! omega = L / I_perp + (1 / I_axial - 1 / I_perp) (L . e3) e3.
//! ```
//!
//! **Step: kick, rotate, kick** (the symplectic splitting of rigid-body dynamics into kicks and
//! free rotation; Dullweber, Leimkuhler & McLachlan 1997, J. Chem. Phys. 107:5840):
//!
//! ```text
//! V += dt/2 (F / M + g);   L += dt/2 T
//! e3 <- Rot(L / |L|, Omega dt) e3,   Omega = |L| / I_perp;   X += dt V
//! (forces at the new X, e3, with the members' velocities from V, omega)
//! V += dt/2 (F / M + g);   L += dt/2 T
//! ```
//!
//! For a symmetric top the torque-free motion is elementary: de3/dt = omega x e3 = (L / I_perp)
//! x e3, since the second term of omega is parallel to e3. So the axis precesses about the fixed
//! L at Omega, and the rotation step is exact when there is no torque. The step is second
//! order and time-reversible, and conserves |L| and the free rotor's energy to rounding. Its
//! translational part is velocity Verlet's, which is exact for the constant acceleration g, so a
//! dimer in free flight stepped n times equals the closed form [`RigidState::free_flight`] at
//! n dt up to rounding, the property closed-form free flight rests on for spheres
//! ([`super::free_flight`]). LIGGGHTS (`fix multisphere`, Richardson iteration on a quaternion)
//! and YADE (clumps, Fincham's leapfrog on the angular momentum) are second order but not exact
//! for a free rotor.
//!
//! **Loads**: F = sum F_i, T = sum (x_i - X) x F_i + sum tau_i over the member spheres'
//! contact forces F_i (N) and torques tau_i (N m) about their own centres ([`BodyLoad::of`]).

use super::integrator::KickReport;
use super::state::Particles;
use nalgebra::Vector3;

/// A 3-vector of f64 (units of whatever it holds).
type V3 = Vector3<f64>;

/// Mass properties of a rigid dimer (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DimerInertia {
    /// Total mass M = 2 m (kg).
    pub mass: f64,
    /// Moment of inertia about the axis, I_axial = (4/5) m r^2 (kg m^2).
    pub axial: f64,
    /// Moment of inertia about any axis through the centre perpendicular to e3,
    /// I_perp = 2 [(2/5) m r^2 + m (s/2)^2] (kg m^2).
    pub perpendicular: f64,
    /// Distance of each member's centre from the centre of mass, s/2 (m).
    pub half_separation: f64,
}

impl DimerInertia {
    /// Two solid spheres of mass `sphere_mass` (kg) and radius `radius` (m) whose centres are
    /// `separation` (m) apart.
    pub fn of(sphere_mass: f64, radius: f64, separation: f64) -> DimerInertia {
        let own = 0.4 * sphere_mass * radius * radius;
        let half = 0.5 * separation;
        DimerInertia {
            mass: 2.0 * sphere_mass,
            axial: 2.0 * own,
            perpendicular: 2.0 * (own + sphere_mass * half * half),
            half_separation: half,
        }
    }
}

/// The force (N) and torque about the centre of mass (N m) on a body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyLoad {
    /// Force (N), gravity excluded.
    pub force: V3,
    /// Torque about the centre of mass (N m).
    pub torque: V3,
}

impl BodyLoad {
    /// The load of the members' contact forces `forces` (N) acting at their centres `members`
    /// (m) and their torques `torques` about those centres (N m), on a body whose centre of
    /// mass is `centre` (m).
    pub fn of(centre: V3, members: [V3; 2], forces: [V3; 2], torques: [V3; 2]) -> BodyLoad {
        let mut load = BodyLoad {
            force: V3::zeros(),
            torque: V3::zeros(),
        };
        for k in 0..2 {
            load.force += forces[k];
            load.torque += (members[k] - centre).cross(&forces[k]) + torques[k];
        }
        load
    }
}

/// The state of a rigid dimer (SI, lab frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidState {
    /// Centre of mass X (m).
    pub centre: V3,
    /// Velocity of the centre of mass V (m/s).
    pub velocity: V3,
    /// Unit axis e3, from member 0 to member 1.
    pub axis: V3,
    /// Angular momentum about the centre of mass L (kg m^2/s).
    pub angular_momentum: V3,
}

impl RigidState {
    /// A dimer at `centre` (m) moving at `velocity` (m/s), its axis along `axis` (any length
    /// but zero) and turning at `omega` (rad/s): L = I_axial (omega . e3) e3 + I_perp
    /// (omega - (omega . e3) e3).
    pub fn new(centre: V3, velocity: V3, axis: V3, omega: V3, d: &DimerInertia) -> RigidState {
        let axis = axis / axis.norm();
        let along = omega.dot(&axis);
        let across = omega - axis * along;
        RigidState {
            centre,
            velocity,
            axis,
            angular_momentum: axis * (d.axial * along) + across * d.perpendicular,
        }
    }

    /// Angular velocity omega (rad/s), from L and e3 (module documentation).
    pub fn angular_velocity(&self, d: &DimerInertia) -> V3 {
        let l = self.angular_momentum;
        l / d.perpendicular
            + self.axis * ((1.0 / d.axial - 1.0 / d.perpendicular) * l.dot(&self.axis))
    }

    /// Rotational kinetic energy, L . omega / 2 (J).
    pub fn rotational_energy(&self, d: &DimerInertia) -> f64 {
        0.5 * self.angular_momentum.dot(&self.angular_velocity(d))
    }

    /// The members' centres (m): member 0 at X - (s/2) e3, member 1 at X + (s/2) e3.
    pub fn members(&self, d: &DimerInertia) -> [V3; 2] {
        let half = self.axis * d.half_separation;
        [self.centre - half, self.centre + half]
    }

    /// The members' velocities (m/s), V + omega x (x_i - X).
    pub fn member_velocities(&self, d: &DimerInertia) -> [V3; 2] {
        let spin = self
            .angular_velocity(d)
            .cross(&(self.axis * d.half_separation));
        [self.velocity - spin, self.velocity + spin]
    }

    /// Half a kick: V += h (F / M + g), L += h T, over `h` (s) under gravity `g` (m/s^2).
    pub fn kick(&mut self, load: &BodyLoad, d: &DimerInertia, g: V3, h: f64) {
        self.velocity += load.force * (h / d.mass) + g * h;
        self.angular_momentum += load.torque * h;
    }

    /// The drift of a step `dt` (s): the exact torque-free rotation of the axis about L, then
    /// X += dt V.
    pub fn drift(&mut self, d: &DimerInertia, dt: f64) {
        self.axis = precessed(self.axis, self.angular_momentum, d, dt);
        self.centre += self.velocity * dt;
    }

    /// The state after `tau` (s) of free flight under gravity `g` (m/s^2), in closed form:
    /// X + V tau + g tau^2 / 2, V + g tau, L unchanged, e3 precessed about L by
    /// Omega tau = |L| tau / I_perp.
    pub fn free_flight(&self, d: &DimerInertia, g: V3, tau: f64) -> RigidState {
        let fall = g * tau;
        RigidState {
            centre: self.centre + self.velocity * tau + fall * (0.5 * tau),
            velocity: self.velocity + fall,
            axis: precessed(self.axis, self.angular_momentum, d, tau),
            angular_momentum: self.angular_momentum,
        }
    }
}

/// `axis` turned about the angular momentum `l` by |l| tau / I_perp (Rodrigues' formula),
/// renormalised; unchanged when l = 0.
fn precessed(axis: V3, l: V3, d: &DimerInertia, tau: f64) -> V3 {
    let size = l.norm();
    if size == 0.0 {
        return axis;
    }
    let k = l / size;
    let (sin, cos) = (size * tau / d.perpendicular).sin_cos();
    let turned = axis * cos + k.cross(&axis) * sin + k * (k.dot(&axis) * (1.0 - cos));
    turned / turned.norm()
}

/// The rigid dimers of a lower layer, as the engine steps them: dimer k's members are
/// particles 2k (at X - (s/2) e3) and 2k + 1, which the force loop treats as spheres; their
/// forces and torques are gathered into the body's load, and their positions, velocities and
/// spins are written from the body after every kick.
#[derive(Debug, Clone)]
pub struct Dimers {
    /// Mass properties (every dimer alike).
    pub inertia: DimerInertia,
    /// Each dimer's state.
    pub states: Vec<RigidState>,
}

impl Dimers {
    /// `count` dimers made of the particles 0..2 count as placed: centre at their midpoint,
    /// axis from 2k to 2k + 1, velocity their mean, no spin. `separation` (m) must be the
    /// members' distance, as placement makes it.
    pub fn of_members(p: &Particles, count: usize, separation: f64) -> Dimers {
        let mass = 1.0 / p.inv_mass[0];
        let inertia = DimerInertia::of(mass, p.radius[0], separation);
        let states = (0..count)
            .map(|k| {
                let (a, b) = (2 * k, 2 * k + 1);
                RigidState::new(
                    (p.pos[a] + p.pos[b]) * 0.5,
                    (p.vel[a] + p.vel[b]) * 0.5,
                    p.pos[b] - p.pos[a],
                    V3::zeros(),
                    &inertia,
                )
            })
            .collect();
        debug_assert!(
            (0..count).all(|k| {
                let gap = (p.pos[2 * k + 1] - p.pos[2 * k]).norm();
                (gap - separation).abs() <= 1e-12 * separation
            }),
            "members not at the separation"
        );
        Dimers { inertia, states }
    }

    /// The particles that are members: 0..2 count.
    pub fn members(&self) -> std::ops::Range<usize> {
        0..2 * self.states.len()
    }

    /// Kicks every dimer by `dt_kick` (s) with its members' present load (under gravity
    /// `gravity_z` (m/s^2) along z) and, with `drift = Some(dt)`, drifts it over dt and zeroes
    /// the members' forces (the next step's are accumulated there); without, the forces are
    /// kept (the step is closed). The members are then written from their bodies. The report
    /// covers the members' speeds against `v_max` (m/s).
    pub fn kick_and_drift(
        &mut self,
        p: &mut Particles,
        (dt_kick, drift): (f64, Option<f64>),
        gravity_z: f64,
        v_max: f64,
    ) -> KickReport {
        let g = V3::new(0.0, 0.0, gravity_z);
        let d = self.inertia;
        let mut report = KickReport {
            max_speed2: 0.0,
            runaway: false,
        };
        for (k, body) in self.states.iter_mut().enumerate() {
            let (a, b) = (2 * k, 2 * k + 1);
            let load = BodyLoad::of(
                body.centre,
                [p.pos[a], p.pos[b]],
                [p.force[a], p.force[b]],
                [p.torque[a], p.torque[b]],
            );
            body.kick(&load, &d, g, dt_kick);
            if let Some(dt) = drift {
                body.drift(&d, dt);
                for i in [a, b] {
                    p.force[i] = V3::zeros();
                    p.torque[i] = V3::zeros();
                }
            }
            let (x, v, w) = (
                body.members(&d),
                body.member_velocities(&d),
                body.angular_velocity(&d),
            );
            for (m, i) in [a, b].into_iter().enumerate() {
                (p.pos[i], p.vel[i], p.omega[i]) = (x[m], v[m], w);
                let v2 = v[m].norm_squared();
                #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN speed is a runaway
                let outside = !(v2 < v_max * v_max);
                report.runaway |= outside;
                report.max_speed2 = report.max_speed2.max(v2);
            }
        }
        report
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::geometry::ContactGeom;
    use crate::contact::normal::{AtStep, Clipped, LinearNormal, NormalLaw};
    use proptest::prelude::*;

    /// The paper's lower spheres: steel, d = 3.2 mm (docs/dimers.md, section 3.1).
    const RADIUS: f64 = 1.6e-3;
    fn sphere_mass() -> f64 {
        7900.0 * 4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3)
    }

    #[test]
    fn the_mass_properties_are_those_of_the_table_of_docs_dimers() {
        // docs/dimers.md, 3.1: s = 3.2, 4.0, 4.8 mm.
        let m = sphere_mass();
        for (s, axial, perpendicular) in [
            (3.2e-3, 2.7759e-10, 9.7157e-10),
            (4.0e-3, 2.7759e-10, 1.3619e-9),
            (4.8e-3, 2.7759e-10, 1.8390e-9),
        ] {
            let d = DimerInertia::of(m, RADIUS, s);
            assert!((d.mass / 2.7109e-4 - 1.0).abs() < 1e-4, "{d:?}");
            assert!((d.axial / axial - 1.0).abs() < 1e-4, "{d:?}");
            assert!(
                (d.perpendicular / perpendicular - 1.0).abs() < 1e-4,
                "{d:?}"
            );
        }
    }

    /// The free rotor of docs/dimers.md 3.5 (and of `docs/dimers/calc/rotor.py`): axis x,
    /// omega0 = (200, 0, 50) rad/s, s = 4.0 mm, stepped 20000 times at dt = 8e-7 s (0.016 s):
    /// |L| and E constant to rounding, the axis where the closed form puts it, E = 7.254237e-6 J
    /// and Omega = 64.51 rad/s as the script prints.
    #[test]
    fn a_free_rotor_precesses_about_its_angular_momentum_as_the_closed_form_says() {
        let d = DimerInertia::of(sphere_mass(), RADIUS, 4.0e-3);
        let start = RigidState::new(
            V3::zeros(),
            V3::zeros(),
            V3::x(),
            V3::new(200.0, 0.0, 50.0),
            &d,
        );
        let (energy, size) = (start.rotational_energy(&d), start.angular_momentum.norm());
        assert!((energy / 7.254237e-6 - 1.0).abs() < 1e-6, "E = {energy:e}");
        assert!((size / d.perpendicular / 64.51 - 1.0).abs() < 1e-4);
        let (dt, steps) = (8e-7, 20_000);
        let mut s = start;
        let none = BodyLoad {
            force: V3::zeros(),
            torque: V3::zeros(),
        };
        for _ in 0..steps {
            s.kick(&none, &d, V3::zeros(), 0.5 * dt);
            s.drift(&d, dt);
            s.kick(&none, &d, V3::zeros(), 0.5 * dt);
        }
        let exact = start.free_flight(&d, V3::zeros(), steps as f64 * dt);
        let angle = s.axis.cross(&exact.axis).norm();
        assert!(angle < 1e-12, "axis {angle:e} rad from the closed form");
        assert!((s.angular_momentum.norm() / size - 1.0).abs() < 1e-14);
        assert!((s.rotational_energy(&d) / energy - 1.0).abs() < 1e-13);
        // The axis really moved: 1.03 rad of precession.
        assert!(s.axis.dot(&V3::x()) < 0.9, "{:?}", s.axis);
    }

    proptest! {
        /// Without contacts a stepped dimer follows the closed form to rounding: position,
        /// velocity and axis after n steps of dt equal one free flight of n dt.
        #[test]
        fn a_stepped_free_dimer_equals_its_closed_form_flight(
            v in [-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0],
            w in [-500.0f64..500.0, -500.0f64..500.0, -500.0f64..500.0],
            a in [-1.0f64..1.0, -1.0f64..1.0, 0.1f64..1.0],
            steps in 1usize..400,
        ) {
            let d = DimerInertia::of(sphere_mass(), RADIUS, 4.0e-3);
            let g = V3::new(0.0, 0.0, -9.81);
            let start = RigidState::new(V3::new(0.0, 0.0, 0.01), V3::from(v), V3::from(a), V3::from(w), &d);
            let dt = 8e-7;
            let none = BodyLoad { force: V3::zeros(), torque: V3::zeros() };
            let mut s = start;
            for _ in 0..steps {
                s.kick(&none, &d, g, 0.5 * dt);
                s.drift(&d, dt);
                s.kick(&none, &d, g, 0.5 * dt);
            }
            let exact = start.free_flight(&d, g, steps as f64 * dt);
            let scale = steps as f64 * 1e-15;
            prop_assert!((s.centre - exact.centre).norm() <= scale * 0.02, "{:?} {:?}", s.centre, exact.centre);
            prop_assert!((s.velocity - exact.velocity).norm() <= scale * 2.0);
            prop_assert!((s.axis - exact.axis).norm() <= scale * 10.0);
            prop_assert_eq!(s.angular_momentum, exact.angular_momentum);
        }
    }

    /// omega_y (rad/s) of a dimer (s = 4.0 mm) whose axis is 30 degrees above the horizontal,
    /// landing at 0.1204 m/s on its lower sphere on a plane, frictionless, under the linear
    /// spring-dashpot clipped at zero (k_n = 2.5e6 N/m, gamma_n = 9.395 N s/m), 6e-5 s after the
    /// lower sphere touches, stepped at `dt` (s).
    fn tilted_landing(dt: f64) -> f64 {
        let d = DimerInertia::of(sphere_mass(), RADIUS, 4.0e-3);
        let tilt = 30f64.to_radians();
        let axis = V3::new(tilt.cos(), 0.0, tilt.sin());
        let centre = V3::new(0.0, 0.0, d.half_separation * tilt.sin() + RADIUS);
        let v0 = V3::new(0.0, 0.0, -0.1204);
        let mut s = RigidState::new(centre, v0, axis, V3::zeros(), &d);
        let law = LinearNormal {
            kn: 2.5e6,
            gamma_n: 9.395,
            m_eff: d.mass,
        };
        let g = V3::new(0.0, 0.0, -9.81);
        let load = |s: &RigidState| {
            let (x, v) = (s.members(&d), s.member_velocities(&d));
            let mut forces = [V3::zeros(); 2];
            for k in 0..2 {
                let geom = ContactGeom::new(V3::z(), RADIUS - x[k].z, v[k]);
                if geom.delta > 0.0 {
                    forces[k] = V3::z() * AtStep::<Clipped>::force(&law, &geom, dt);
                }
            }
            BodyLoad::of(s.centre, x, forces, [V3::zeros(); 2])
        };
        let mut f = load(&s);
        for _ in 0..(6e-5 / dt).round() as usize {
            s.kick(&f, &d, g, 0.5 * dt);
            s.drift(&d, dt);
            f = load(&s);
            s.kick(&f, &d, g, 0.5 * dt);
        }
        s.angular_velocity(&d).y
    }

    /// The tilted landing of docs/dimers.md 1.3 against `docs/dimers/calc/tilt_ref.py clip`
    /// (the same law stepped at 1e-9 s): 39.9019 rad/s, within 1e-2 at the presets' dt = t_c/25
    /// = 8e-7 s and 1e-3 at t_c/250 (where LIGGGHTS's multisphere gives 40.1288 and 39.9184,
    /// YADE's clump 40.1346 and 39.9242).
    #[test]
    fn a_tilted_landing_spins_the_dimer_as_the_fine_step_reference() {
        let reference = 39.9019;
        for (dt, tolerance) in [(8e-7, 1e-2), (8e-8, 1e-3)] {
            let omega = tilted_landing(dt);
            assert!(
                (omega / reference - 1.0).abs() < tolerance,
                "dt = {dt:e}: omega_y = {omega} rad/s against {reference}"
            );
        }
    }
}
