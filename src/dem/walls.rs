//! Plate motion and the frame of integration: where the plate is, how fast it moves, and what
//! gravity the spheres feel, at time t = n dt.
//!
//! Lab frame: z_p = A sin(w t + phi), v_p = A w cos(w t + phi), gravity -g.
//! Plate frame: z_p = v_p = 0, gravity -g + A w^2 sin(w t + phi) (the plate's acceleration
//! -A w^2 sin(...) removed), which is exact for a rigid cell.

use crate::scene::{Frame, Scene};

/// The drive as the engine evaluates it.
#[derive(Debug, Clone, Copy)]
pub struct PlateDrive {
    /// Peak amplitude A (m).
    pub amplitude: f64,
    /// Angular frequency w (rad/s).
    pub omega: f64,
    /// Phase phi (rad).
    pub phase: f64,
    /// g (m/s^2).
    pub gravity: f64,
    /// Frame of integration.
    pub frame: Frame,
}

/// Kinematics at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateState {
    /// Plate height z_p (m) in the integration frame.
    pub z: f64,
    /// Plate velocity v_p (m/s) in the integration frame.
    pub vz: f64,
    /// Vertical acceleration of free flight (m/s^2): -g, or -g + A w^2 sin(w t + phi).
    pub gravity_z: f64,
}

impl PlateDrive {
    /// The drive of a scene.
    pub fn of(scene: &Scene) -> PlateDrive {
        PlateDrive {
            amplitude: scene.drive.amplitude(scene.gravity),
            omega: scene.drive.omega(),
            phase: scene.drive.phase,
            gravity: scene.gravity,
            frame: scene.drive.frame,
        }
    }

    /// Plate state at time `t` (s).
    #[inline]
    pub fn at(&self, t: f64) -> PlateState {
        let (s, c) = (self.omega * t + self.phase).sin_cos();
        match self.frame {
            Frame::Lab => PlateState {
                z: self.amplitude * s,
                vz: self.amplitude * self.omega * c,
                gravity_z: -self.gravity,
            },
            Frame::Plate => PlateState {
                z: 0.0,
                vz: 0.0,
                gravity_z: -self.gravity + self.amplitude * self.omega * self.omega * s,
            },
        }
    }

    /// Lab-frame plate height at time `t` (s), whatever the integration frame.
    pub fn lab_height(&self, t: f64) -> f64 {
        self.amplitude * (self.omega * t + self.phase).sin()
    }
}
