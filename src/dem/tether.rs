//! Loose dimers (`lower_layer.body = { kind = "loose_dimer", play, stop_restitution }`): lower
//! spheres 2k and 2k + 1 are free spheres held by a one-sided tether, the experiment's rod
//! "that allowed the two spheres to separate up to 1.6 mm" (Combs et al.; docs/dimers.md 3.2).
//!
//! With centres x_a, x_b, r = |x_b - x_a|, n = (x_b - x_a) / r and the tether length
//! L = d + play, the stretch is delta = r - L. While delta > 0 the tether pulls the two centres
//! together with the clipped linear spring-dashpot of the contacts (the same law, turned
//! round):
//!
//! ```text
//! T = max(0, k_c delta + gamma_c d(delta)/dt),   d(delta)/dt = (v_b - v_a) . n,
//! F_a = +T n,   F_b = -T n,
//! ```
//!
//! and nothing below L: the spheres are free there and touch as any two lower spheres do (their
//! pair stays in the neighbour list). k_c and gamma_c are `contact::formulas::normal_coefficients`
//! for the scene's collision time t_c, the stop restitution e_c and the pair's effective mass
//! m/2, so a stop lasts t_c and returns e_c of the separation speed, as a contact would. The
//! rod is not a body here: docs/dimers.md 3.2 shows its own spheres shield a rod thinner than
//! 1.03 mm (from lower spheres) or 1.59 mm (from the tracer) at every s within the play.

use super::state::Particles;
use crate::contact::formulas::{normal_coefficients, FormulaError};
use crate::scene::NormalForceSetting;
use nalgebra::Vector3;

/// The tethers of the loose dimers formed by particles 0..2 `count`, 2k and 2k + 1 a pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tethers {
    /// Number of dimers.
    pub count: usize,
    /// Tether length L = d + play (m): the largest slack distance of the two centres.
    pub length: f64,
    /// Stop stiffness k_c (N/m).
    pub stiffness: f64,
    /// Stop damping gamma_c (N s/m).
    pub damping: f64,
}

impl Tethers {
    /// The tethers of `count` loose dimers of spheres of mass `mass` (kg) and diameter
    /// `diameter` (m), with `play` (m), stop restitution `stop_restitution` and collision time
    /// `collision_time` (s).
    pub fn new(
        count: usize,
        diameter: f64,
        mass: f64,
        play: f64,
        stop_restitution: f64,
        collision_time: f64,
    ) -> Result<Tethers, FormulaError> {
        let c = normal_coefficients(
            stop_restitution,
            collision_time,
            0.5 * mass,
            NormalForceSetting::Clipped,
        )?;
        Ok(Tethers {
            count,
            length: diameter + play,
            stiffness: c.kn,
            damping: c.gamma_n,
        })
    }

    /// Adds each stretched tether's pull to its two spheres' forces (N), from the positions
    /// and velocities they hold now.
    pub fn add_forces(&self, p: &mut Particles) {
        self.add(&p.pos, &p.vel, &mut p.force);
    }

    /// [`Self::add_forces`] on the arrays: positions (m), velocities (m/s), forces (N).
    fn add(&self, pos: &[Vector3<f64>], vel: &[Vector3<f64>], force: &mut [Vector3<f64>]) {
        for k in 0..self.count {
            let (a, b) = (2 * k, 2 * k + 1);
            let d = pos[b] - pos[a];
            let r = d.norm();
            if r <= self.length {
                continue;
            }
            let n = d / r;
            let stretch_rate = (vel[b] - vel[a]).dot(&n);
            let pull = (self.stiffness * (r - self.length) + self.damping * stretch_rate).max(0.0);
            force[a] += pull * n;
            force[b] -= pull * n;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two spheres separating along x at relative speed u, integrated by velocity Verlet with
    /// the tether alone: they are stopped at L and come back at e_c u (to the step's error),
    /// after a stop of about t_c.
    #[test]
    fn a_stretched_tether_stops_the_spheres_and_returns_the_stop_restitution() {
        let (m, d, play, t_c) = (1.35543e-4, 3.2e-3, 1.6e-3, 2e-5);
        for e_c in [0.3, 0.7, 1.0] {
            let tethers = Tethers::new(1, d, m, play, e_c, t_c).unwrap();
            let u = 0.05;
            let mut pos = [
                Vector3::new(-0.5 * (d + play) + 1e-6, 0.0, 0.0),
                Vector3::new(0.5 * (d + play) - 1e-6, 0.0, 0.0),
            ];
            let mut vel = [
                Vector3::new(-0.5 * u, 0.0, 0.0),
                Vector3::new(0.5 * u, 0.0, 0.0),
            ];
            let mut force = [Vector3::zeros(); 2];
            let dt = t_c / 250.0;
            let mut pulled = 0usize;
            for _ in 0..20_000 {
                for i in 0..2 {
                    vel[i] += 0.5 * dt * force[i] / m;
                    pos[i] += dt * vel[i];
                    force[i] = Vector3::zeros();
                }
                tethers.add(&pos, &vel, &mut force);
                for i in 0..2 {
                    vel[i] += 0.5 * dt * force[i] / m;
                }
                if force[1] != Vector3::zeros() {
                    pulled += 1;
                }
            }
            let back = (vel[1] - vel[0]).x;
            assert!(
                (back / u + e_c).abs() < 0.01,
                "e_c {e_c}: came back at {back} m/s from {u} m/s"
            );
            let stop = pulled as f64 * dt;
            assert!(
                (stop / t_c - 1.0).abs() < 0.02,
                "e_c {e_c}: pulled for {stop} s, t_c {t_c} s"
            );
            // Momentum is kept: the pull is internal.
            assert!((vel[0] + vel[1]).norm() < 1e-15);
        }
    }

    /// Below its length the tether does nothing, whatever the spheres do.
    #[test]
    fn a_slack_tether_adds_no_force() {
        let tethers = Tethers::new(1, 3.2e-3, 1.35543e-4, 1.6e-3, 0.3, 2e-5).unwrap();
        let pos = [Vector3::zeros(), Vector3::new(4.79e-3, 0.0, 0.0)];
        let vel = [Vector3::zeros(), Vector3::new(10.0, 3.0, -2.0)];
        let mut force = [Vector3::zeros(); 2];
        tethers.add(&pos, &vel, &mut force);
        assert_eq!(force, [Vector3::zeros(); 2]);
    }
}
