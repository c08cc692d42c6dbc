//! Streaming Flyvbjerg-Petersen blocking of per-frame totals, with delta-method errors of
//! <v^2> and of the flatness at every block length.
//!
//! Level k holds blocks of 2^k consecutive frames. For each completed block b the totals
//! n_b (samples), s2_b = sum v^2 (m^2/s^2) and s4_b = sum v^4 (m^4/s^4) enter running sums of
//! the block totals and of all their cross products, so memory is O(log frames) and the run's
//! frames are never stored. Blocks of independent runs are independent blocks: a merge adds the
//! per-level sums and drops every partial block.
//!
//! # Error formulas (delta method over blocks)
//! With B completed blocks at a level and N = sum n_b, S2 = sum s2_b, S4 = sum s4_b taken over
//! those blocks, treat the blocks as B independent draws. A ratio estimator R = f(N, S2, S4)
//! linearised about the totals has relative fluctuation sum_b u_b with u_b = sum_j
//! (d ln R / d ln T_j) t_{j,b} / T_j; the u_b average to zero because the log-derivatives of a
//! ratio of homogeneous degree 0 sum to zero. The sample variance of the B blocks then gives
//! Var(R) = R^2 B/(B-1) sum_b u_b^2.
//! - <v^2> = S2/N: u_b = s2_b/S2 - n_b/N, so
//!   Var(<v^2>) = <v^2>^2 B/(B-1) [sum s2^2/S2^2 - 2 sum n s2/(N S2) + sum n^2/N^2].
//! - F = S4 N / S2^2: u_b = s4_b/S4 + n_b/N - 2 s2_b/S2, so
//!   Var(F) = F^2 B/(B-1) [sum s4^2/S4^2 + sum n^2/N^2 + 4 sum s2^2/S2^2
//!   + 2 sum n s4/(N S4) - 4 sum s2 s4/(S2 S4) - 4 sum n s2/(N S2)].
//!
//! Each bracketed term is of order 1/B while their combination is of order sigma_rel^2/B, so
//! every sum is compensated ([`NeumaierSum`]); block totals themselves are built pairwise.

use super::integrity::{add_count, CountOverflow};
use super::moments::FrameTotals;
use super::sum::NeumaierSum;

/// Totals of one block (sample count, sum v^2 in m^2/s^2, sum v^4 in m^4/s^4).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct BlockTotals {
    #[serde(with = "super::exact")]
    n: f64,
    #[serde(with = "super::exact")]
    s2: f64,
    #[serde(with = "super::exact")]
    s4: f64,
}

impl BlockTotals {
    fn joined(self, later: BlockTotals) -> BlockTotals {
        BlockTotals {
            n: self.n + later.n,
            s2: self.s2 + later.s2,
            s4: self.s4 + later.s4,
        }
    }
}

/// Running sums of the completed blocks of one level.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct Level {
    blocks: u64,
    n: NeumaierSum,
    s2: NeumaierSum,
    s4: NeumaierSum,
    n_n: NeumaierSum,
    s2_s2: NeumaierSum,
    s4_s4: NeumaierSum,
    n_s2: NeumaierSum,
    n_s4: NeumaierSum,
    s2_s4: NeumaierSum,
    /// First half of the block of the next level, waiting for its second half.
    pending: Option<BlockTotals>,
}

impl Level {
    fn record(&mut self, b: BlockTotals) {
        self.blocks += 1;
        self.n.add(b.n);
        self.s2.add(b.s2);
        self.s4.add(b.s4);
        self.n_n.add(b.n * b.n);
        self.s2_s2.add(b.s2 * b.s2);
        self.s4_s4.add(b.s4 * b.s4);
        self.n_s2.add(b.n * b.s2);
        self.n_s4.add(b.n * b.s4);
        self.s2_s4.add(b.s2 * b.s4);
    }

    fn merge(&mut self, other: &Level) -> Result<(), CountOverflow> {
        add_count(&mut self.blocks, other.blocks, "blocks")?;
        for (mine, theirs) in self.sums_mut().into_iter().zip(other.sums()) {
            mine.merge(theirs);
        }
        self.pending = None;
        Ok(())
    }

    /// Whether every sum and the pending block are finite numbers.
    fn is_finite(&self) -> bool {
        let pending = self
            .pending
            .is_none_or(|b| b.n.is_finite() && b.s2.is_finite() && b.s4.is_finite());
        pending && self.sums().iter().all(|s| s.is_finite())
    }

    fn sums(&self) -> [&NeumaierSum; 9] {
        [
            &self.n,
            &self.s2,
            &self.s4,
            &self.n_n,
            &self.s2_s2,
            &self.s4_s4,
            &self.n_s2,
            &self.n_s4,
            &self.s2_s4,
        ]
    }

    fn sums_mut(&mut self) -> [&mut NeumaierSum; 9] {
        [
            &mut self.n,
            &mut self.s2,
            &mut self.s4,
            &mut self.n_n,
            &mut self.s2_s2,
            &mut self.s4_s4,
            &mut self.n_s2,
            &mut self.n_s4,
            &mut self.s2_s4,
        ]
    }
}

/// Standard errors at one block length.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LevelError {
    /// Block length (frames), 2^level.
    pub block_frames: u64,
    /// Completed blocks at this length.
    pub blocks: u64,
    /// Standard error of <v^2> (m^2/s^2); None with fewer than 2 blocks or no signal.
    pub mean_v2_err: Option<f64>,
    /// Standard error of the flatness (dimensionless); None as for `mean_v2_err`.
    pub flatness_err: Option<f64>,
}

/// The blocking hierarchy of one group.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Blocking {
    levels: Vec<Level>,
}

impl Blocking {
    /// Adds the totals of the next frame (a block of level 0) and completes the blocks above it.
    pub fn push_frame(&mut self, totals: &FrameTotals) {
        let mut block = BlockTotals {
            n: totals.count as f64,
            s2: totals.sum_v2,
            s4: totals.sum_v4,
        };
        let mut k = 0;
        loop {
            if k == self.levels.len() {
                self.levels.push(Level::default());
            }
            let level = &mut self.levels[k];
            level.record(block);
            match level.pending.take() {
                None => {
                    level.pending = Some(block);
                    return;
                }
                Some(first) => block = first.joined(block),
            }
            k += 1;
        }
    }

    /// Adds the blocks of an independent run; partial blocks of both are dropped. Refuses a
    /// block count that would overflow (this blocking is then partly merged and is to be
    /// dropped).
    pub fn merge(&mut self, other: &Blocking) -> Result<(), CountOverflow> {
        if other.levels.len() > self.levels.len() {
            self.levels.resize(other.levels.len(), Level::default());
        }
        for level in &mut self.levels {
            level.pending = None;
        }
        for (mine, theirs) in self.levels.iter_mut().zip(&other.levels) {
            mine.merge(theirs)?;
        }
        Ok(())
    }

    /// Why a blocking read from a file cannot be one bilayer built, if it cannot: more
    /// levels than a u64 frame count has, or a sum that is not finite.
    pub fn implausible(&self) -> Option<String> {
        if self.levels.len() as u64 > super::integrity::MAX_LEVELS {
            return Some(format!("{} blocking levels", self.levels.len()));
        }
        let k = self.levels.iter().position(|l| !l.is_finite())?;
        Some(format!("blocking level {k} holds a sum that is not finite"))
    }

    /// Errors at every level that has at least one completed block, shortest blocks first.
    pub fn level_errors(&self) -> Vec<LevelError> {
        self.levels
            .iter()
            .enumerate()
            .filter(|(_, level)| level.blocks > 0)
            .map(|(k, level)| level_error(k, level))
            .collect()
    }
}

fn level_error(k: usize, level: &Level) -> LevelError {
    let b = level.blocks as f64;
    let (n, s2, s4) = (level.n.value(), level.s2.value(), level.s4.value());
    let usable = level.blocks >= 2 && n > 0.0 && s2 > 0.0;
    let bessel = b / (b - 1.0);
    let mean_v2 = s2 / n;
    let flatness = s4 * n / (s2 * s2);
    let v2_bracket = level.s2_s2.value() / (s2 * s2) - 2.0 * level.n_s2.value() / (n * s2)
        + level.n_n.value() / (n * n);
    let f_bracket = level.s4_s4.value() / (s4 * s4)
        + level.n_n.value() / (n * n)
        + 4.0 * level.s2_s2.value() / (s2 * s2)
        + 2.0 * level.n_s4.value() / (n * s4)
        - 4.0 * level.s2_s4.value() / (s2 * s4)
        - 4.0 * level.n_s2.value() / (n * s2);
    let err = |value: f64, bracket: f64| (value * value * bessel * bracket.max(0.0)).sqrt();
    LevelError {
        block_frames: 1u64 << k,
        blocks: level.blocks,
        mean_v2_err: usable.then(|| err(mean_v2, v2_bracket)),
        flatness_err: usable.then(|| err(flatness, f_bracket)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(values: &[f64]) -> FrameTotals {
        let mut t = FrameTotals::default();
        values.iter().for_each(|&v| t.add(v));
        t
    }

    #[test]
    fn counts_complete_blocks_per_level() {
        let mut blocking = Blocking::default();
        for _ in 0..11 {
            blocking.push_frame(&frame(&[1.0]));
        }
        let blocks: Vec<_> = blocking
            .level_errors()
            .iter()
            .map(|l| (l.block_frames, l.blocks))
            .collect();
        assert_eq!(blocks, vec![(1, 11), (2, 5), (4, 2), (8, 1)]);
    }

    #[test]
    fn mean_v2_error_matches_the_direct_ratio_variance() {
        // Frames of one sample each: Var(<v^2>) = B/(B-1) sum (v_b^2 - m)^2 / B^2.
        let values = [0.5, -1.0, 2.0, 0.25, -0.75, 1.5];
        let mut blocking = Blocking::default();
        values
            .iter()
            .for_each(|&v| blocking.push_frame(&frame(&[v])));
        let b = values.len() as f64;
        let m: f64 = values.iter().map(|v| v * v).sum::<f64>() / b;
        let direct: f64 = values.iter().map(|v| (v * v - m).powi(2)).sum::<f64>() / (b * (b - 1.0));
        let level0 = blocking.level_errors()[0];
        let got = level0.mean_v2_err.unwrap();
        assert!(
            (got - direct.sqrt()).abs() < 1e-14,
            "{got} vs {}",
            direct.sqrt()
        );
    }

    #[test]
    fn merge_keeps_complete_blocks_only() {
        let mut a = Blocking::default();
        let mut b = Blocking::default();
        (0..3).for_each(|_| a.push_frame(&frame(&[1.0, 2.0])));
        (0..5).for_each(|_| b.push_frame(&frame(&[3.0])));
        a.merge(&b).unwrap();
        let blocks: Vec<_> = a.level_errors().iter().map(|l| l.blocks).collect();
        assert_eq!(blocks, vec![8, 3, 1]);
        a.push_frame(&frame(&[1.0]));
        let after: Vec<_> = a.level_errors().iter().map(|l| l.blocks).collect();
        assert_eq!(after, vec![9, 3, 1], "a partial block survived the merge");
    }
}
