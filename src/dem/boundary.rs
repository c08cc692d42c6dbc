//! The horizontal boundary, a type parameter of the engine: a circular side wall, or periodic
//! x/y with minimum image. A periodic box has no side wall and a circular cell no wrapping.

use nalgebra::Vector3;

/// Horizontal topology of the cell.
pub trait Boundary: Copy + Send + Sync + 'static {
    /// Whether spheres meet a cylindrical side wall.
    const HAS_SIDE_WALL: bool;
    /// The separation vector a - b reduced by minimum image (m).
    fn separation(&self, d: Vector3<f64>) -> Vector3<f64>;
    /// Puts a position back into the primary cell.
    fn wrap(&self, p: &mut Vector3<f64>);
    /// Puts a position any number of periods away back into the primary cell (the closed-form
    /// arcs of [`super::free_flight`], which may cross a seam more than once).
    fn wrap_far(&self, p: &mut Vector3<f64>);
    /// Radius of the side wall (m); infinite without one.
    fn wall_radius(&self) -> f64;
}

/// A circular cell of radius `radius` (m) centred on the z axis.
#[derive(Debug, Clone, Copy)]
pub struct Circular {
    /// Inner radius R of the side wall (m).
    pub radius: f64,
}

/// A box [0, lx) x [0, ly) periodic in x and y.
#[derive(Debug, Clone, Copy)]
pub struct Periodic {
    /// Period along x (m).
    pub lx: f64,
    /// Period along y (m).
    pub ly: f64,
}

impl Boundary for Circular {
    const HAS_SIDE_WALL: bool = true;
    #[inline(always)]
    fn separation(&self, d: Vector3<f64>) -> Vector3<f64> {
        d
    }
    #[inline(always)]
    fn wrap(&self, _: &mut Vector3<f64>) {}
    fn wrap_far(&self, _: &mut Vector3<f64>) {}
    fn wall_radius(&self) -> f64 {
        self.radius
    }
}

impl Boundary for Periodic {
    const HAS_SIDE_WALL: bool = false;
    /// Both points lie in the primary cell, so one shift by a period suffices (and avoids
    /// `round`, a library call on baseline x86-64).
    #[inline(always)]
    fn separation(&self, d: Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            nearest_image(d.x, self.lx),
            nearest_image(d.y, self.ly),
            d.z,
        )
    }
    /// A particle moves far less than a period per step, so one shift suffices.
    #[inline(always)]
    fn wrap(&self, p: &mut Vector3<f64>) {
        p.x = into_period(p.x, self.lx);
        p.y = into_period(p.y, self.ly);
    }
    fn wrap_far(&self, p: &mut Vector3<f64>) {
        p.x = into_period(p.x.rem_euclid(self.lx), self.lx);
        p.y = into_period(p.y.rem_euclid(self.ly), self.ly);
    }
    fn wall_radius(&self) -> f64 {
        f64::INFINITY
    }
}

/// d reduced to [-L/2, L/2] for |d| < 3L/2: d - L, d + L or d, exactly those bits.
///
/// Branch-free: which side of the seam a pair lies on changes from pair to pair, and the two
/// nested branches this replaces were some 15 % of ph's pair loop (docs/performance.md). The
/// selects compile to bit masks; the shift is L, -L or +0, and d - (+0) is d for every d,
/// -0 included.
#[inline(always)]
fn nearest_image(d: f64, period: f64) -> f64 {
    let half = 0.5 * period;
    let up = if d > half { period } else { 0.0 };
    let down = if d < -half { period } else { 0.0 };
    d - (up - down)
}

/// x put into [0, L) for -L <= x < 2L.
#[inline(always)]
fn into_period(x: f64, period: f64) -> f64 {
    if x < 0.0 {
        let y = x + period;
        // x just below 0 rounds to exactly L.
        if y >= period {
            0.0
        } else {
            y
        }
    } else if x >= period {
        x - period
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The minimum image as first written, with branches: the reference for the branch-free one.
    fn nearest_image_branching(d: f64, period: f64) -> f64 {
        if d > 0.5 * period {
            d - period
        } else if d < -0.5 * period {
            d + period
        } else {
            d
        }
    }

    proptest! {
        #[test]
        fn the_branch_free_minimum_image_is_the_branching_one_bit_for_bit(
            period in 1e-4f64..1.0,
            fraction in -1.49f64..1.49,
        ) {
            // The seams themselves and the values next to them, where a rounding would show.
            for d in [fraction * period, 0.5 * period, -0.5 * period,
                      (0.5 * period).next_up(), (-0.5 * period).next_down(), 0.0, -0.0] {
                let image = nearest_image(d, period);
                prop_assert_eq!(image.to_bits(), nearest_image_branching(d, period).to_bits(),
                    "d = {}, L = {}", d, period);
                prop_assert!(image.abs() <= 0.5 * period, "{} outside the half period", image);
            }
        }
    }
}
