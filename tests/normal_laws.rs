//! The normal force laws by themselves: never attractive when clipped, zero while the
//! surfaces are apart for the whole kick window, continuous where the onset-resolved law
//! switches between its branches, and the discrete map of [`discrete_exact`]'s coefficients
//! has exactly the eigenvalues of the physical damped oscillation.

use bilayer::contact::normal::{
    discrete_exact, AtStep, Attractive, Clipped, LinearNormal, NormalLaw, OnsetResolved,
};
use bilayer::contact::ContactGeom;
use nalgebra::Vector3;
use proptest::prelude::*;

/// A pair: (k_n N/m, gamma_n N s/m, m_eff kg, dt s) from a mass, a collision time, a
/// restitution (textbook law) and steps per collision.
fn pair() -> impl Strategy<Value = (f64, f64, f64, f64)> {
    (1e-5f64..1e-3, 1e-5f64..1e-4, 0.1f64..0.99, 5.0f64..200.0).prop_map(|(m, tc, e, n)| {
        let w = std::f64::consts::PI / tc;
        let beta = -e.ln() / tc;
        (m * (w * w + beta * beta), 2.0 * m * beta, m, tc / n)
    })
}

fn force<L: NormalLaw<Params = LinearNormal>>(
    p: (f64, f64, f64, f64),
    delta: f64,
    delta_dot: f64,
) -> f64 {
    let (kn, gamma_n, m, dt) = p;
    let law = LinearNormal {
        kn,
        gamma_n,
        m_eff: m,
    };
    let z = Vector3::z();
    // The normal law reads the overlap and its rate; the contact approaches along -z.
    let g = ContactGeom::new(z, delta, z * -delta_dot);
    assert_eq!(g.delta_dot, delta_dot);
    L::force(&law, &g, dt)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// A clipped law never pulls, whatever the overlap and its rate.
    #[test]
    fn clipped_laws_are_never_attractive(p in pair(), delta in -1e-5f64..1e-5, rate in -2.0f64..2.0) {
        prop_assert!(force::<AtStep<Clipped>>(p, delta, rate) >= 0.0);
        prop_assert!(force::<OnsetResolved<Clipped>>(p, delta, rate) >= 0.0);
    }

    /// Surfaces apart for the whole window [t - dt/2, t + dt/2] (delta + |delta_dot| dt/2 <= 0)
    /// feel no force in the onset-resolved law, attractive or clipped.
    #[test]
    fn no_force_without_overlap_in_the_window(p in pair(), gap in 0.0f64..1e-5, rate in -2.0f64..2.0) {
        let delta = -gap - rate.abs() * 0.5 * p.3;
        prop_assert_eq!(force::<OnsetResolved<Attractive>>(p, delta, rate), 0.0);
        prop_assert_eq!(force::<OnsetResolved<Clipped>>(p, delta, rate), 0.0);
    }

    /// Away from the contact's ends (overlap beyond |delta_dot| dt/2 and a clipped force far
    /// from zero) the onset-resolved law is the plain spring-dashpot of its coefficients.
    #[test]
    fn inside_a_contact_the_onset_resolved_law_is_the_plain_force(p in pair(), depth in 1.0f64..10.0, rate in -2.0f64..2.0) {
        let (kn, gamma_n, _, dt) = p;
        let delta = depth * (rate.abs() * 0.5 * dt + 1e-9);
        let plain = kn * delta + gamma_n * rate;
        prop_assert_eq!(force::<OnsetResolved<Attractive>>(p, delta, rate), plain);
        prop_assert_eq!(force::<AtStep<Attractive>>(p, delta, rate), plain);
        prop_assert_eq!(force::<AtStep<Clipped>>(p, delta, rate), plain.max(0.0));
    }

    /// The onset-resolved law is continuous in the overlap: where a contact starts or ends
    /// inside the window (delta = |delta_dot| dt/2, between the partial-window and the plain
    /// branch), where it vanishes (delta = -|delta_dot| dt/2), and, clipped, where the force
    /// vanishes inside the window.
    ///
    /// Not covered, because it is not so: clipped, at delta = |delta_dot| dt/2 when the force
    /// *also* vanishes inside that window (|F| < |dF/dt| dt/2, a slow separation), the plain
    /// branch averages the clipped force over the window and the partial-window branch does
    /// not; the jump is ~1 % of the force there (e.g. k_n = 9.9e5 N/m, gamma_n = 0.153 N s/m,
    /// m = 1e-5 kg, dt = 2e-6 s, delta_dot = -1 mm/s: 8.35e-4 N below, 8.41e-4 N above).
    #[test]
    fn the_onset_resolved_law_is_continuous(p in pair(), rate in prop_oneof![-2.0f64..-1e-3, 1e-3f64..2.0], side in 0usize..3) {
        let (kn, gamma_n, m, dt) = p;
        let h = 0.5 * dt;
        let at = match side {
            0 => rate.abs() * h,
            1 => -rate.abs() * h,
            // Where the clipped force k delta + g rate crosses zero (inside the plain branch
            // when that overlap is deep enough; otherwise another point of the same branch).
            _ => (-gamma_n * rate / kn).max(2.0 * rate.abs() * h),
        };
        let scale = kn * rate.abs() * dt + gamma_n * rate.abs() + kn * at.abs();
        let eps = 1e-9 * (rate.abs() * dt + at.abs());
        // The clipped force vanishing inside the window at the branch switch: see above.
        let plain = kn * at + gamma_n * rate;
        let force_rate = kn * rate - gamma_n * plain / m;
        let clipped_jumps = side == 0 && force_rate < 0.0 && plain.abs() < -force_rate * h;
        let mut laws = vec![(
            "attractive",
            force::<OnsetResolved<Attractive>>(p, at - eps, rate),
            force::<OnsetResolved<Attractive>>(p, at + eps, rate),
        )];
        if !clipped_jumps {
            laws.push((
                "clipped",
                force::<OnsetResolved<Clipped>>(p, at - eps, rate),
                force::<OnsetResolved<Clipped>>(p, at + eps, rate),
            ));
        }
        for (name, below, above) in laws {
            prop_assert!(
                (below - above).abs() <= 1e-6 * scale,
                "{name} at delta = {at:e} m (m {m:e}): {below:e} N below, {above:e} N above"
            );
        }
    }

    /// Velocity Verlet with the dashpot on the half-step velocity, given [`discrete_exact`]'s
    /// coefficients, is the linear map (x_{n+1}, v_{n+1/2}) -> (x_{n+2}, v_{n+3/2}) whose
    /// eigenvalues are exp((-beta +- i w) dt) of the physical oscillator: the overlap at the
    /// steps is the exact damped oscillation.
    #[test]
    fn the_discrete_map_has_the_physical_eigenvalues(p in pair()) {
        let (kn, gamma_n, m, dt) = p;
        let (kd, gd) = discrete_exact(kn, gamma_n, m, dt);
        // v' = v - dt (kd/m x + gd/m v); x' = x + dt v'.
        let (a, b) = (kd / m * dt, gd / m * dt);
        let map = [[1.0 - a * dt, dt * (1.0 - b)], [-a, 1.0 - b]];
        let trace = map[0][0] + map[1][1];
        let det = map[0][0] * map[1][1] - map[0][1] * map[1][0];
        let beta = gamma_n / (2.0 * m);
        let w = (kn / m - beta * beta).sqrt();
        // Complex pair: modulus sqrt(det), argument acos(trace / (2 sqrt(det))).
        let modulus = det.sqrt();
        let argument = (trace / (2.0 * modulus)).clamp(-1.0, 1.0).acos();
        prop_assert!(trace * trace < 4.0 * det, "real eigenvalues: trace {trace}, det {det}");
        prop_assert!((modulus / (-beta * dt).exp() - 1.0).abs() < 1e-9, "modulus {modulus} vs {}", (-beta * dt).exp());
        prop_assert!((argument / (w * dt) - 1.0).abs() < 1e-6, "argument {argument} vs w dt {}", w * dt);
    }
}
