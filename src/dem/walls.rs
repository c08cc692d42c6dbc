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
        self.state_of_phase(s, c)
    }

    /// Plate state at the phase whose sine and cosine are `s` and `c`.
    #[inline]
    fn state_of_phase(&self, s: f64, c: f64) -> PlateState {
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

/// The plate's phase w t + phi on a time grid of step dt, advanced a step at a time by the
/// angle-addition rule (sin(a + b) = sin a cos b + cos a sin b, and so for cos) instead of a
/// sine and a cosine per step, and evaluated afresh every [`PlateClock::RESYNC_STEPS`] steps,
/// so that the rounding it accumulates stays below ~1e-13 of the amplitude. Its states differ
/// from [`PlateDrive::at`]'s by rounding only.
#[derive(Debug, Clone, Copy)]
pub struct PlateClock {
    step: u64,
    sin: f64,
    cos: f64,
    sin_dt: f64,
    cos_dt: f64,
    dt: f64,
}

impl PlateClock {
    /// Steps between two evaluations of the phase afresh.
    pub const RESYNC_STEPS: u64 = 256;

    /// The clock at `step` of the grid of step `dt` (s).
    pub fn new(drive: &PlateDrive, step: u64, dt: f64) -> PlateClock {
        let (sin_dt, cos_dt) = (drive.omega * dt).sin_cos();
        let (sin, cos) = (drive.omega * step as f64 * dt + drive.phase).sin_cos();
        PlateClock {
            step,
            sin,
            cos,
            sin_dt,
            cos_dt,
            dt,
        }
    }

    /// The plate state at `step`: one rotation from the last step asked for, or afresh.
    #[inline]
    pub fn at(&mut self, drive: &PlateDrive, step: u64) -> PlateState {
        if step == self.step + 1 && !step.is_multiple_of(Self::RESYNC_STEPS) {
            let sin = self.sin * self.cos_dt + self.cos * self.sin_dt;
            self.cos = self.cos * self.cos_dt - self.sin * self.sin_dt;
            self.sin = sin;
            self.step = step;
        } else if step != self.step {
            *self = PlateClock::new(drive, step, self.dt);
        }
        drive.state_of_phase(self.sin, self.cos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clock_follows_the_sinusoid_to_rounding() {
        let drive = PlateDrive {
            amplitude: 1.43e-4,
            omega: 2.0 * std::f64::consts::PI * 70.0,
            phase: 0.3,
            gravity: 9.81,
            frame: Frame::Lab,
        };
        let dt = 8e-7;
        let mut clock = PlateClock::new(&drive, 7, dt);
        let mut worst: f64 = 0.0;
        for step in 8..20_000 {
            let exact = drive.at(step as f64 * dt);
            let clocked = clock.at(&drive, step);
            worst = worst.max((exact.z - clocked.z).abs() / drive.amplitude);
            worst = worst.max((exact.vz - clocked.vz).abs() / (drive.amplitude * drive.omega));
        }
        assert!(worst < 1e-13, "relative deviation {worst:e}");
        // A jump is evaluated afresh.
        let exact = drive.at(123_456.0 * dt);
        assert_eq!(clock.at(&drive, 123_456), exact);
    }
}
