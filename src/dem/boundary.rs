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
    /// Radius of the side wall (m); infinite without one. A polygonal wall's faces are tangent
    /// to this circle (it is the polygon's inscribed circle), so no sphere touches a face while
    /// its centre is more than its radius inside it: the exact cylinder's bounds hold for both.
    fn wall_radius(&self) -> f64;
    /// Flat faces of a polygonal side wall ([`Circular::face_contacts`]); 0 for an exact
    /// cylinder or no side wall.
    fn side_faces(&self) -> u32;
}

/// A circular cell of radius `radius` (m) centred on the z axis.
#[derive(Debug, Clone, Copy)]
pub struct Circular {
    /// Inner radius R of the side wall (m).
    pub radius: f64,
    /// 0: an exact cylinder. N > 0: N flat faces tangent to the circle of radius R, face k
    /// centred at angle 2 pi k / N (the YADE script's side wall).
    pub faces: u32,
}

/// A sphere's contact with one flat face of a polygonal side wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceContact {
    /// The face's index k (its centre at angle 2 pi k / N).
    pub face: u32,
    /// Unit normal from the face into the sphere: the face's inward normal.
    pub normal: Vector3<f64>,
    /// Overlap r - (distance from the centre to the face's plane) (m); > -reach.
    pub overlap: f64,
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
    fn side_faces(&self) -> u32 {
        self.faces
    }
}

impl Circular {
    /// Calls `touch` for each face of the polygonal wall within `reach` (m) of touching a
    /// sphere of radius `r` (m) centred at (`x`, `y`), in increasing order of angle from the
    /// nearest face's first neighbours in reach. A face counts when the sphere's foot point on
    /// its plane lies on the face (between its two corners): the nearest point of the face is
    /// then that foot point and the contact is a plane contact along the face's normal. From
    /// inside the polygon a foot point beyond a corner is always on the next face, which is
    /// nearer, so a corner is never a contact of its own: near a corner a sphere touches
    /// either face, or both, each along its own normal. Also valid beyond the cylinder of
    /// radius R (the polygon's corners lie R / cos(pi/N) from the axis).
    pub fn face_contacts(
        &self,
        x: f64,
        y: f64,
        r: f64,
        reach: f64,
        mut touch: impl FnMut(FaceContact),
    ) {
        let n = self.faces;
        let rho = x.hypot(y);
        let within = self.radius - r - reach;
        if n == 0 || rho <= within {
            return;
        }
        let sector = std::f64::consts::TAU / f64::from(n);
        // A face at angle D from the centre's direction is within reach only if its plane is,
        // rho cos D > R - r - reach: the faces to visit lie within D_max of the nearest.
        let d_max = (within / rho).clamp(-1.0, 1.0).acos();
        let span = (d_max / sector).ceil() as i64 + 1;
        let nearest = (y.atan2(x) / sector).round() as i64;
        let (first, last) = if 2 * span + 1 >= i64::from(n) {
            (0, i64::from(n) - 1)
        } else {
            (nearest - span, nearest + span)
        };
        let half_width = self.radius * (0.5 * sector).tan();
        for k in first..=last {
            let face = k.rem_euclid(i64::from(n)) as u32;
            let (sin, cos) = (sector * f64::from(face)).sin_cos();
            let along = -x * sin + y * cos;
            if along.abs() > half_width {
                continue;
            }
            let overlap = r - (self.radius - (x * cos + y * sin));
            if overlap > -reach {
                let normal = Vector3::new(-cos, -sin, 0.0);
                touch(FaceContact {
                    face,
                    normal,
                    overlap,
                });
            }
        }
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
    fn side_faces(&self) -> u32 {
        0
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
