//! The Pareto front of (error, cost) points: those no other point beats on both.

/// Marks, for each (error, cost) pair, whether it is on the front: no other point has an error
/// and a cost both at most as large and one strictly smaller. Points with a non-finite error or
/// cost are never on the front.
pub fn mark_pareto_front(points: &[(f64, f64)]) -> Vec<bool> {
    points
        .iter()
        .map(|&(e, c)| {
            e.is_finite()
                && c.is_finite()
                && !points.iter().any(|&(e2, c2)| {
                    e2.is_finite() && c2.is_finite() && e2 <= e && c2 <= c && (e2 < e || c2 < c)
                })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::mark_pareto_front;

    #[test]
    fn dominated_and_non_finite_points_are_off_the_front() {
        let points = [
            (0.1, 1.0),
            (0.01, 10.0),
            (0.1, 5.0),
            (0.05, 20.0),
            (f64::NAN, 0.1),
        ];
        assert_eq!(
            mark_pareto_front(&points),
            vec![true, true, false, false, false]
        );
    }

    #[test]
    fn equal_points_are_both_on_the_front() {
        assert_eq!(
            mark_pareto_front(&[(0.1, 1.0), (0.1, 1.0)]),
            vec![true, true]
        );
    }
}
