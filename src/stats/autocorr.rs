//! Streaming autocorrelation of a per-frame series with gaps, and its integrated
//! autocorrelation time.
//!
//! The series x_t is a per-frame group mean (of v in m/s, or of v^2 in m^2/s^2); a frame in which
//! the group has no sample (the tracer outside a radial cut) is a gap. A window of the last L
//! values is kept; for every lag l < L the sums over pairs (x_{t-l}, x_t) with both present of
//! 1, x_{t-l}, x_t and x_{t-l} x_t are accumulated, so
//! C(l) = <x_{t-l} x_t> - <x_{t-l}> <x_t> over those pairs, rho(l) = C(l) / C(0), and
//! tau_int = 1/2 + sum_{l=1}^{W-1} rho(l) (frames), where W is the first lag with rho(W) < 0
//! (Sokal's convention: Var(mean of n frames) = 2 tau_int Var(x) / n, and tau_int = tau for a
//! correlation exp(-t/tau) with tau >> 1 frame).
//!
//! The inner loop uses plain sums over chunks of [`CHUNK_FRAMES`] frames, folded into
//! compensated totals; lags vectorise because gaps are weights 0, not branches.

use super::sum::NeumaierSum;

/// Lags kept (frames): 256 frames are 0.27 s at 955 fps, about nine correlation times of the
/// paper's layers (~30 ms).
pub const WINDOW: usize = 256;

/// Frames summed plainly before the chunk enters the compensated totals.
const CHUNK_FRAMES: u32 = 1024;

/// Per-lag sums over pairs with both values present.
#[derive(Debug, Clone, PartialEq)]
struct LagSums {
    pairs: Vec<f64>,
    earlier: Vec<f64>,
    later: Vec<f64>,
    product: Vec<f64>,
}

impl LagSums {
    fn zeros() -> LagSums {
        LagSums {
            pairs: vec![0.0; WINDOW],
            earlier: vec![0.0; WINDOW],
            later: vec![0.0; WINDOW],
            product: vec![0.0; WINDOW],
        }
    }

    fn columns(&self) -> [&Vec<f64>; 4] {
        [&self.pairs, &self.earlier, &self.later, &self.product]
    }
}

/// The autocorrelation accumulator of one series.
#[derive(Debug, Clone, PartialEq)]
pub struct AutoCorrelation {
    /// Weights (1 present, 0 gap) of the last WINDOW frames, stored twice (length 2 WINDOW) so
    /// that `past_weight[head..head + WINDOW]` lists them newest first without copying.
    past_weight: Vec<f64>,
    /// Weight times value, laid out as `past_weight`.
    past_weighted: Vec<f64>,
    head: usize,
    chunk: LagSums,
    chunk_frames: u32,
    /// Compensated totals per lag: pairs, earlier, later, product.
    totals: Vec<[NeumaierSum; 4]>,
}

impl Default for AutoCorrelation {
    fn default() -> Self {
        AutoCorrelation {
            past_weight: vec![0.0; 2 * WINDOW],
            past_weighted: vec![0.0; 2 * WINDOW],
            head: 0,
            chunk: LagSums::zeros(),
            chunk_frames: 0,
            totals: vec![[NeumaierSum::default(); 4]; WINDOW],
        }
    }
}

/// The integrated autocorrelation time of one series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TauEstimate {
    /// tau_int (frames).
    pub frames: f64,
    /// True if rho stayed positive over the whole window, so `frames` is only a lower bound.
    pub window_exceeded: bool,
}

impl AutoCorrelation {
    /// Adds the next frame's value, or None for a frame without samples.
    pub fn push(&mut self, value: Option<f64>) {
        let (w, wx) = value.map_or((0.0, 0.0), |x| (1.0, x));
        self.head = (self.head + WINDOW - 1) % WINDOW;
        let h = self.head;
        for buffer in [(&mut self.past_weight, w), (&mut self.past_weighted, wx)] {
            buffer.0[h] = buffer.1;
            buffer.0[h + WINDOW] = buffer.1;
        }
        let past_w = &self.past_weight[h..h + WINDOW];
        let past_wx = &self.past_weighted[h..h + WINDOW];
        let c = &mut self.chunk;
        let sums = c.pairs.iter_mut().zip(&mut c.earlier).zip(&mut c.later);
        for ((((pairs, earlier), later), product), (pw, pwx)) in
            sums.zip(&mut c.product).zip(past_w.iter().zip(past_wx))
        {
            *pairs += w * pw;
            *earlier += w * pwx;
            *later += wx * pw;
            *product += wx * pwx;
        }
        self.chunk_frames += 1;
        if self.chunk_frames == CHUNK_FRAMES {
            self.fold_chunk();
        }
    }

    fn fold_chunk(&mut self) {
        let folded = self.current_totals();
        self.totals = folded;
        self.chunk = LagSums::zeros();
        self.chunk_frames = 0;
    }

    /// Totals including the open chunk, without changing the accumulator.
    fn current_totals(&self) -> Vec<[NeumaierSum; 4]> {
        let mut totals = self.totals.clone();
        for (j, column) in self.chunk.columns().into_iter().enumerate() {
            for (lag, &x) in column.iter().enumerate() {
                totals[lag][j].add(x);
            }
        }
        totals
    }

    /// Adds the pair sums of an independent run; no pair spans the two runs.
    pub fn merge(&mut self, other: &AutoCorrelation) {
        let theirs = other.current_totals();
        let mut mine = self.current_totals();
        for (m, t) in mine.iter_mut().zip(&theirs) {
            for j in 0..4 {
                m[j].merge(&t[j]);
            }
        }
        *self = AutoCorrelation {
            totals: mine,
            ..AutoCorrelation::default()
        };
    }

    /// C(l) for lags 0..WINDOW, stopping at the first lag without pairs (units of x^2).
    fn covariances(&self) -> Vec<f64> {
        self.current_totals()
            .iter()
            .map(|[pairs, earlier, later, product]| {
                let n = pairs.value();
                product.value() / n - (earlier.value() / n) * (later.value() / n)
            })
            .take_while(|c| c.is_finite())
            .collect()
    }

    /// tau_int, or None when the series has no variance (or fewer than two values).
    pub fn tau(&self) -> Option<TauEstimate> {
        let c = self.covariances();
        let c0 = *c.first()?;
        if c0 <= 0.0 || c.len() < 2 {
            return None;
        }
        let positive: Vec<f64> = c[1..]
            .iter()
            .map(|cl| cl / c0)
            .take_while(|&rho| rho >= 0.0)
            .collect();
        Some(TauEstimate {
            frames: 0.5 + positive.iter().sum::<f64>(),
            window_exceeded: positive.len() == c.len() - 1,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alternating_series_is_anticorrelated_at_lag_one() {
        let mut ac = AutoCorrelation::default();
        (0..100).for_each(|t| ac.push(Some(if t % 2 == 0 { 1.0 } else { -1.0 })));
        let tau = ac.tau().unwrap();
        assert_eq!(tau.frames, 0.5);
        assert!(!tau.window_exceeded);
    }

    #[test]
    fn gaps_break_pairs_and_a_constant_series_has_no_tau() {
        let mut ac = AutoCorrelation::default();
        (0..10).for_each(|t| ac.push((t % 2 == 0).then_some(3.0)));
        let totals = ac.current_totals();
        assert_eq!(totals[0][0].value(), 5.0);
        assert_eq!(totals[1][0].value(), 0.0);
        assert_eq!(totals[2][0].value(), 4.0);
        assert!(ac.tau().is_none());
    }

    #[test]
    fn a_trend_longer_than_the_window_is_flagged() {
        let mut ac = AutoCorrelation::default();
        (0..4 * WINDOW).for_each(|t| ac.push(Some(t as f64)));
        assert!(ac.tau().unwrap().window_exceeded);
    }
}
