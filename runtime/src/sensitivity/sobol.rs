//! Sobol indices by Saltelli sampling, independent of the simulator: the Sobol
//! low-discrepancy sequence, the design matrices A, B and A_B^i, the first-order and
//! total-effect estimators and their bootstrap confidence intervals.
//!
//! References:
//! - A. Saltelli, P. Annoni, I. Azzini, F. Campolongo, M. Ratto, S. Tarantola (2010),
//!   "Variance based sensitivity analysis of model output. Design and estimator for the total
//!   sensitivity index", Comput. Phys. Commun. 181:259–270: the design (their Table 1) and
//!   the first-order estimator (their Table 2, (b)).
//! - M. J. W. Jansen (1999), "Analysis of variance designs for model output", Comput. Phys.
//!   Commun. 117:35–43: the total-effect estimator (Saltelli et al. 2010, Table 2, (f)).
//! - S. Joe, F. Y. Kuo (2008), "Constructing Sobol sequences with better two-dimensional
//!   projections", SIAM J. Sci. Comput. 30:2635–2654: the direction numbers
//!   (`new-joe-kuo-6.21201`, dimensions 1 to 32).
//! - B. Efron, R. Tibshirani (1993), "An Introduction to the Bootstrap": percentile intervals.

use crate::sensitivity::SensitivityError;

/// Most dimensions of the Sobol sequence here: Joe and Kuo's first 32, so at most 16
/// parameters (A and B take d dimensions each).
pub const MAX_DIMENSIONS: usize = 32;

/// Most parameters of a design: half of [`MAX_DIMENSIONS`].
pub const MAX_PARAMETERS: usize = MAX_DIMENSIONS / 2;

/// Most base samples N: the sequence is indexed by 32-bit integers.
pub const MAX_SAMPLES: usize = 1 << 31;

/// Most bootstrap resamples: each holds two indices per parameter until the intervals are
/// drawn.
pub const MAX_RESAMPLES: usize = 100_000;

/// The seed of the design's digital shift: one design for one d and N, on every machine.
pub const DESIGN_SEED: u64 = 0x5a17_e111_2010_0001;

/// Bits of each coordinate of the sequence.
const BITS: usize = 32;

/// Joe and Kuo's `new-joe-kuo-6.21201` for dimensions 2 to 32: the degree s of the primitive
/// polynomial, its inner coefficients a (bit s−2 is the coefficient of x^{s−1}, down to bit 0
/// for x) and the initial direction numbers m_1 … m_s. Dimension 1 is the van der Corput
/// sequence in base 2.
const JOE_KUO: [(u32, u32, &[u32]); MAX_DIMENSIONS - 1] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
    (6, 19, &[1, 1, 1, 15, 7, 5]),
    (6, 22, &[1, 3, 1, 15, 13, 25]),
    (6, 25, &[1, 1, 5, 5, 19, 61]),
    (7, 1, &[1, 3, 7, 11, 23, 15, 103]),
    (7, 4, &[1, 3, 7, 13, 13, 15, 69]),
    (7, 7, &[1, 1, 3, 13, 7, 35, 63]),
    (7, 8, &[1, 3, 5, 9, 1, 25, 53]),
    (7, 14, &[1, 3, 1, 13, 9, 35, 107]),
    (7, 19, &[1, 3, 1, 5, 27, 61, 31]),
    (7, 21, &[1, 1, 5, 11, 19, 41, 61]),
    (7, 28, &[1, 3, 5, 3, 3, 13, 69]),
    (7, 31, &[1, 1, 7, 13, 1, 19, 1]),
    (7, 32, &[1, 3, 7, 5, 13, 49, 47]),
    (7, 37, &[1, 1, 5, 11, 21, 17, 19]),
    (7, 41, &[1, 1, 1, 1, 5, 29, 89]),
    (7, 42, &[1, 3, 3, 15, 15, 41, 95]),
];

/// The Sobol sequence in Gray-code order (as Antonov and Saleev, and SciPy's `Sobol`), every
/// coordinate in [0, 1): unscrambled (point 0 is the origin) or with a digital shift.
#[derive(Clone, Debug)]
pub struct SobolSequence {
    /// The direction numbers v_k = m_k / 2^k of each dimension, as 32-bit fractions.
    directions: Vec<[u32; BITS]>,
    /// Each dimension's digital shift, XORed into its 32 bits; 0 unscrambled.
    shift: Vec<u32>,
}

impl SobolSequence {
    /// The sequence in `dimensions` dimensions, 1 to [`MAX_DIMENSIONS`].
    pub fn new(dimensions: usize) -> Result<SobolSequence, SensitivityError> {
        if dimensions == 0 || dimensions > MAX_DIMENSIONS {
            return Err(SensitivityError::Design(format!(
                "the Sobol sequence here has 1 to {MAX_DIMENSIONS} dimensions, not {dimensions}"
            )));
        }
        let mut directions = Vec::with_capacity(dimensions);
        let mut first = [0u32; BITS];
        for (k, v) in first.iter_mut().enumerate() {
            *v = 1 << (BITS - 1 - k);
        }
        directions.push(first);
        for &(s, a, m) in &JOE_KUO[..dimensions - 1] {
            let s = s as usize;
            let mut v = [0u32; BITS];
            for k in 0..s {
                v[k] = m[k] << (BITS - 1 - k);
            }
            // Bratley and Fox's recurrence (ACM TOMS 659)
            for k in s..BITS {
                let mut value = v[k - s] ^ (v[k - s] >> s);
                for i in 1..s {
                    if (a >> (s - 1 - i)) & 1 == 1 {
                        value ^= v[k - i];
                    }
                }
                v[k] = value;
            }
            directions.push(v);
        }
        Ok(SobolSequence {
            shift: vec![0; dimensions],
            directions,
        })
    }

    /// The sequence with a random digital shift drawn from `seed`: each dimension's bits
    /// XORed with one pseudo-random 32-bit word (splitmix64). A digital net stays a digital
    /// net with the same quality parameter, and coordinates that the unscrambled sequence
    /// repeats across dimensions (dimensions 1 and 3 hold the same values in another order)
    /// no longer coincide.
    pub fn digitally_shifted(mut self, seed: u64) -> SobolSequence {
        let mut rng = SplitMix64::new(seed);
        for shift in &mut self.shift {
            *shift = (rng.next_u64() >> 32) as u32;
        }
        self
    }

    /// The number of dimensions.
    pub fn dimensions(&self) -> usize {
        self.directions.len()
    }

    /// Point `index` of the sequence, one coordinate in [0, 1) per dimension.
    pub fn point(&self, index: u32) -> Vec<f64> {
        let gray = index ^ (index >> 1);
        self.directions
            .iter()
            .zip(&self.shift)
            .map(|(v, &shift)| {
                let bits = (0..BITS)
                    .filter(|&k| (gray >> k) & 1 == 1)
                    .fold(shift, |x, k| x ^ v[k]);
                f64::from(bits) / 4_294_967_296.0
            })
            .collect()
    }
}

/// Which matrix of the design a run's point comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Block {
    /// A.
    A,
    /// B.
    B,
    /// A_B^i: A with column i (from 0) taken from B.
    AB(usize),
}

/// A Saltelli design of `samples` base samples for `parameters` parameters: N·(d + 2) runs.
///
/// Run `j·(d + 2)` is row j of A, run `j·(d + 2) + 1` row j of B and run `j·(d + 2) + 2 + i`
/// row j of A_B^i, so any contiguous stretch or shard of the runs holds whole blocks evenly.
/// Row j of A is the first d coordinates of point j (from 0) of the 2d-dimensional Sobol
/// sequence with the digital shift of [`DESIGN_SEED`], and row j of B its last d; with N a
/// power of two the rows form a digital net. Unshifted, point 0 would be the origin in A
/// and B alike, and dimension 1 and 3 repeat each other's values, so rows of A and B would
/// coincide in a column and add nothing to the estimators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Design {
    /// d, the number of parameters.
    pub parameters: usize,
    /// N, the number of base samples.
    pub samples: usize,
}

impl Design {
    /// A design of `samples` (N ≥ 2) base samples over `parameters` (1 to
    /// [`MAX_PARAMETERS`]) parameters.
    pub fn new(parameters: usize, samples: usize) -> Result<Design, SensitivityError> {
        if parameters == 0 || parameters > MAX_PARAMETERS {
            return Err(SensitivityError::Design(format!(
                "a design has 1 to {MAX_PARAMETERS} parameters, not {parameters}"
            )));
        }
        if !(2..=MAX_SAMPLES).contains(&samples) {
            return Err(SensitivityError::Design(format!(
                "the samples must be 2 to {MAX_SAMPLES}, not {samples}"
            )));
        }
        Ok(Design {
            parameters,
            samples,
        })
    }

    /// The number of runs, N·(d + 2).
    pub fn runs(&self) -> usize {
        self.samples * (self.parameters + 2)
    }

    /// The run index of row `sample` of `block`.
    pub fn run(&self, sample: usize, block: Block) -> usize {
        let offset = match block {
            Block::A => 0,
            Block::B => 1,
            Block::AB(i) => 2 + i,
        };
        sample * (self.parameters + 2) + offset
    }

    /// The points of every run in run order, in the unit cube [0, 1)^d.
    pub fn unit_points(&self) -> Vec<Vec<f64>> {
        let points = DesignPoints::new(*self, vec![(0.0, 1.0); self.parameters]);
        (0..self.runs()).map(|run| points.unit_point(run)).collect()
    }

    /// The points of every run in run order, each coordinate mapped linearly from [0, 1) onto
    /// its range `[lo, hi]` (one per parameter, in the parameters' unit).
    pub fn points(&self, ranges: &[(f64, f64)]) -> Vec<Vec<f64>> {
        let points = DesignPoints::new(*self, ranges.to_vec());
        (0..self.runs()).map(|run| points.point(run)).collect()
    }
}

/// The points of a design made one run at a time, in any order, without the others: point
/// `j` of the Sobol sequence gives row j of A, B and every A_B^i.
#[derive(Clone, Debug)]
pub struct DesignPoints {
    design: Design,
    sequence: SobolSequence,
    ranges: Vec<(f64, f64)>,
}

impl DesignPoints {
    /// The points of `design`, each coordinate mapped from [0, 1) onto its range in `ranges`
    /// (one `(lo, hi)` per parameter).
    pub fn new(design: Design, ranges: Vec<(f64, f64)>) -> DesignPoints {
        let sequence = match SobolSequence::new(2 * design.parameters) {
            Ok(sequence) => sequence.digitally_shifted(DESIGN_SEED),
            Err(_) => unreachable!("Design::new admits at most MAX_PARAMETERS parameters"),
        };
        DesignPoints {
            design,
            sequence,
            ranges,
        }
    }

    /// The design.
    pub fn design(&self) -> &Design {
        &self.design
    }

    /// The point of `run` (below [`Design::runs`]) in the unit cube [0, 1)^d.
    pub fn unit_point(&self, run: usize) -> Vec<f64> {
        let d = self.design.parameters;
        let (sample, offset) = (run / (d + 2), run % (d + 2));
        // sample < MAX_SAMPLES = 2^31 fits in u32
        let x = self.sequence.point(sample as u32);
        let (a, b) = x.split_at(d);
        match offset {
            0 => a.to_vec(),
            1 => b.to_vec(),
            column => {
                let mut ab = a.to_vec();
                ab[column - 2] = b[column - 2];
                ab
            }
        }
    }

    /// The point of `run` (below [`Design::runs`]), each coordinate on its range.
    pub fn point(&self, run: usize) -> Vec<f64> {
        let mut point = self.unit_point(run);
        for (x, &(lo, hi)) in point.iter_mut().zip(&self.ranges) {
            *x = lo + *x * (hi - lo);
        }
        point
    }
}

/// The model outputs of a design, split by block.
#[derive(Clone, Debug, PartialEq)]
pub struct Outputs {
    /// f(A), one per base sample.
    pub a: Vec<f64>,
    /// f(B), one per base sample.
    pub b: Vec<f64>,
    /// f(A_B^i), one vector per parameter, one value per base sample.
    pub ab: Vec<Vec<f64>>,
}

impl Outputs {
    /// The outputs of `design` from one value per run, in run order.
    ///
    /// # Panics
    ///
    /// Panics if `values` does not hold [`Design::runs`] values.
    pub fn from_runs(design: &Design, values: &[f64]) -> Outputs {
        assert_eq!(
            values.len(),
            design.runs(),
            "one value per run of the design"
        );
        let block = |block: Block| -> Vec<f64> {
            (0..design.samples)
                .map(|j| values[design.run(j, block)])
                .collect()
        };
        Outputs {
            a: block(Block::A),
            b: block(Block::B),
            ab: (0..design.parameters)
                .map(|i| block(Block::AB(i)))
                .collect(),
        }
    }

    /// The first-order and total indices of each parameter over the base samples `rows`
    /// (each index into 0..N, repeats allowed), or `None` when the output has no variance
    /// over them.
    fn indices_over(&self, rows: &[usize]) -> Option<Vec<(f64, f64)>> {
        let n = rows.len() as f64;
        let mean = rows.iter().map(|&j| self.a[j] + self.b[j]).sum::<f64>() / (2.0 * n);
        let variance = rows
            .iter()
            .map(|&j| (self.a[j] - mean).powi(2) + (self.b[j] - mean).powi(2))
            .sum::<f64>()
            / (2.0 * n);
        if !(variance > 0.0 && variance.is_finite()) {
            return None;
        }
        Some(
            self.ab
                .iter()
                .map(|ab| {
                    // Saltelli et al. (2010), Table 2 (b): V_i ≈ 1/N Σ f(B)_j (f(A_B^i)_j − f(A)_j),
                    // with f(B) centred on the mean: a shift of f leaves the estimator's
                    // expectation unchanged and its variance grows with the squared mean
                    let first = rows
                        .iter()
                        .map(|&j| (self.b[j] - mean) * (ab[j] - self.a[j]))
                        .sum::<f64>()
                        / n;
                    // Jansen (1999), Table 2 (f): V_Ti ≈ 1/(2N) Σ (f(A)_j − f(A_B^i)_j)²
                    let total = rows
                        .iter()
                        .map(|&j| (self.a[j] - ab[j]).powi(2))
                        .sum::<f64>()
                        / (2.0 * n);
                    (first / variance, total / variance)
                })
                .collect(),
        )
    }
}

/// A parameter's indices with their confidence intervals (all units-free).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Index {
    /// S_i, the first-order index.
    pub first_order: f64,
    /// The confidence interval of S_i (low, high).
    pub first_order_ci: (f64, f64),
    /// S_Ti, the total-effect index.
    pub total: f64,
    /// The confidence interval of S_Ti (low, high).
    pub total_ci: (f64, f64),
}

/// How the confidence intervals are drawn: percentile intervals of bootstrap resamples of
/// the N base samples (rows j of A, B and every A_B^i resampled together).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bootstrap {
    /// B, the number of resamples.
    pub resamples: usize,
    /// The confidence level of the intervals, in (0, 1): 0.95 for 95 %.
    pub confidence: f64,
    /// The seed of the resampling generator: one seed gives one set of intervals.
    pub seed: u64,
}

impl Bootstrap {
    /// An error unless the resamples are 1 to [`MAX_RESAMPLES`] and the confidence level
    /// lies in (0, 1).
    pub fn check(&self) -> Result<(), SensitivityError> {
        if !(1..=MAX_RESAMPLES).contains(&self.resamples) {
            return Err(SensitivityError::Design(format!(
                "the resamples must be 1 to {MAX_RESAMPLES}, not {}",
                self.resamples
            )));
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(SensitivityError::Design(format!(
                "the confidence level must lie between 0 and 1, not {}",
                self.confidence
            )));
        }
        Ok(())
    }
}

impl Default for Bootstrap {
    /// 1000 resamples, 95 % intervals, a fixed seed.
    fn default() -> Bootstrap {
        Bootstrap {
            resamples: 1000,
            confidence: 0.95,
            seed: 0x5eed_50b0_1000_0001,
        }
    }
}

/// Why an output has no indices.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Unavailable {
    /// Every run gave the same value (within rounding).
    #[error("the output does not vary over the ranges")]
    Constant,
}

/// The first-order and total indices of each parameter from `outputs`, with bootstrap
/// confidence intervals as `bootstrap` says.
pub fn indices(outputs: &Outputs, bootstrap: &Bootstrap) -> Result<Vec<Index>, Unavailable> {
    let n = outputs.a.len();
    let all: Vec<usize> = (0..n).collect();
    let estimates = outputs.indices_over(&all).ok_or(Unavailable::Constant)?;
    let scale = outputs
        .a
        .iter()
        .chain(&outputs.b)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let spread = outputs
        .a
        .iter()
        .chain(&outputs.b)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if spread.1 - spread.0 <= 1e-12 * scale {
        return Err(Unavailable::Constant);
    }
    let d = outputs.ab.len();
    let mut first: Vec<Vec<f64>> = vec![Vec::with_capacity(bootstrap.resamples); d];
    let mut total: Vec<Vec<f64>> = vec![Vec::with_capacity(bootstrap.resamples); d];
    let mut rng = SplitMix64::new(bootstrap.seed);
    let mut rows = vec![0; n];
    for _ in 0..bootstrap.resamples {
        for row in &mut rows {
            *row = rng.below(n);
        }
        // a resample without variance has no indices; it is left out of the intervals
        if let Some(resampled) = outputs.indices_over(&rows) {
            for (i, (s, st)) in resampled.into_iter().enumerate() {
                first[i].push(s);
                total[i].push(st);
            }
        }
    }
    let tail = (1.0 - bootstrap.confidence) / 2.0;
    Ok(estimates
        .into_iter()
        .enumerate()
        .map(|(i, (s, st))| Index {
            first_order: s,
            first_order_ci: interval(&mut first[i], tail, s),
            total: st,
            total_ci: interval(&mut total[i], tail, st),
        })
        .collect())
}

/// The `tail` and `1 − tail` quantiles of `values` (linear between order statistics), or
/// `(estimate, estimate)` when there are none.
fn interval(values: &mut [f64], tail: f64, estimate: f64) -> (f64, f64) {
    if values.is_empty() {
        return (estimate, estimate);
    }
    values.sort_by(f64::total_cmp);
    (quantile(values, tail), quantile(values, 1.0 - tail))
}

/// The `q` quantile of sorted `values`, linear between order statistics.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let position = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let below = position.floor() as usize;
    let above = (below + 1).min(sorted.len() - 1);
    let weight = position - below as f64;
    sorted[below] + weight * (sorted[above] - sorted[below])
}

/// Vigna's splitmix64: a small, fast generator, enough for bootstrap resampling, with one
/// stream per seed on every platform.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// The generator started from `seed`.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A number in `0..n` (n ≥ 1), by Lemire's multiply-shift (bias below n / 2^64).
    pub fn below(&mut self, n: usize) -> usize {
        ((u128::from(self.next_u64()) * n as u128) >> 64) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Whether x^s + a_1 x^{s−1} + … + a_{s−1} x + 1 over GF(2) is primitive: the order of x
    /// modulo it is 2^s − 1 (checked by stepping x through every power).
    fn primitive(s: u32, a: u32) -> bool {
        let poly = (1u64 << s) | (u64::from(a) << 1) | 1;
        let period = (1u64 << s) - 1;
        let mut x = 1u64;
        for step in 1..=period {
            x <<= 1;
            if x & (1 << s) != 0 {
                x ^= poly;
            }
            if x == 1 {
                return step == period;
            }
        }
        false
    }

    #[test]
    fn direction_numbers_are_valid() {
        for (dim, &(s, a, m)) in JOE_KUO.iter().enumerate() {
            assert!(primitive(s, a), "dimension {}: not primitive", dim + 2);
            assert_eq!(m.len(), s as usize);
            for (k, &mk) in m.iter().enumerate() {
                assert!(mk % 2 == 1 && mk < 1 << (k + 1), "dimension {}", dim + 2);
            }
            assert!(
                JOE_KUO[..dim].iter().all(|&(s2, a2, _)| (s2, a2) != (s, a)),
                "dimension {}: polynomial repeated",
                dim + 2
            );
        }
    }

    #[test]
    fn first_points_are_scipys() {
        // scipy.stats.qmc.Sobol(d=2, scramble=False).random(8)
        let expected = [
            [0.0, 0.0],
            [0.5, 0.5],
            [0.75, 0.25],
            [0.25, 0.75],
            [0.375, 0.375],
            [0.875, 0.875],
            [0.625, 0.125],
            [0.125, 0.625],
        ];
        let sequence = SobolSequence::new(2).unwrap();
        for (i, e) in expected.iter().enumerate() {
            assert_eq!(sequence.point(i as u32), e.to_vec(), "point {i}");
        }
    }

    #[test]
    fn every_coordinate_is_stratified() {
        // a (0, m, 1)-net in each dimension: the first 2^m points of every coordinate are
        // the multiples of 2^−m, once each
        let sequence = SobolSequence::new(MAX_DIMENSIONS).unwrap();
        let m = 10;
        let mut seen = vec![vec![false; 1 << m]; MAX_DIMENSIONS];
        for i in 0..1u32 << m {
            for (d, x) in sequence.point(i).into_iter().enumerate() {
                let cell = x * f64::from(1u32 << m);
                assert_eq!(cell.fract(), 0.0);
                assert!(!seen[d][cell as usize], "dimension {}", d + 1);
                seen[d][cell as usize] = true;
            }
        }
    }

    #[test]
    fn design_layout() {
        let design = Design::new(3, 4).unwrap();
        assert_eq!(design.runs(), 20);
        let points = design.unit_points();
        assert_eq!(points.len(), 20);
        for j in 0..4 {
            let a = &points[design.run(j, Block::A)];
            let b = &points[design.run(j, Block::B)];
            for i in 0..3 {
                let ab = &points[design.run(j, Block::AB(i))];
                for k in 0..3 {
                    assert_eq!(ab[k], if k == i { b[k] } else { a[k] });
                }
            }
        }
        let scaled = design.points(&[(1.0, 3.0), (-1.0, 1.0), (0.0, 10.0)]);
        assert_eq!(scaled[0][0], 1.0 + 2.0 * points[0][0]);
        assert!(Design::new(0, 4).is_err());
        assert!(Design::new(MAX_PARAMETERS + 1, 4).is_err());
        assert!(Design::new(2, 1).is_err());
    }

    fn estimate(
        d: usize,
        samples: usize,
        ranges: &[(f64, f64)],
        f: impl Fn(&[f64]) -> f64,
    ) -> Vec<Index> {
        let design = Design::new(d, samples).unwrap();
        let values: Vec<f64> = design.points(ranges).iter().map(|x| f(x)).collect();
        indices(&Outputs::from_runs(&design, &values), &Bootstrap::default()).unwrap()
    }

    #[test]
    fn ishigami() {
        let (a, b) = (7.0, 0.1);
        let pi4 = PI.powi(4);
        let pi8 = PI.powi(8);
        // Ishigami and Homma (1990); Saltelli et al., "Global sensitivity analysis: the
        // primer" (2008), §3.5
        let v = a * a / 8.0 + b * pi4 / 5.0 + b * b * pi8 / 18.0 + 0.5;
        let v1 = 0.5 * (1.0 + b * pi4 / 5.0).powi(2);
        let v2 = a * a / 8.0;
        let v13 = b * b * pi8 * (1.0 / 18.0 - 1.0 / 50.0);
        let vt3 = 8.0 * b * b * pi8 / 225.0;
        assert!((v13 - vt3).abs() < 1e-12);
        let first = [v1 / v, v2 / v, 0.0];
        let total = [(v1 + v13) / v, v2 / v, vt3 / v];
        // the values the literature quotes
        for (x, e) in first.iter().zip([0.3139, 0.4424, 0.0]) {
            assert!((x - e).abs() < 5e-5);
        }
        for (x, e) in total.iter().zip([0.5576, 0.4424, 0.2437]) {
            assert!((x - e).abs() < 5e-5);
        }
        let ishigami =
            |x: &[f64]| x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin();
        let samples = 1 << 13;
        let found = estimate(3, samples, &[(-PI, PI); 3], ishigami);
        // With N = 8192 the standard error of these estimators on Ishigami from independent
        // samples is about 0.015 (the bootstrap intervals, which treat the rows as
        // independent, are about ±0.03 at 95 %). The Sobol sequence converges nearly as
        // 1/N rather than 1/√N (about 1e-3 here, observed below 2e-3), so 0.01 leaves a
        // margin of five over the quasi-Monte Carlo error and is still below one Monte
        // Carlo standard error.
        for i in 0..3 {
            let index = found[i];
            assert!(
                (index.first_order - first[i]).abs() < 0.01,
                "S{}: {} vs {}",
                i + 1,
                index.first_order,
                first[i]
            );
            assert!(
                (index.total - total[i]).abs() < 0.01,
                "ST{}: {} vs {}",
                i + 1,
                index.total,
                total[i]
            );
            // the bootstrap intervals hold the exact values and are narrow
            let (lo, hi) = index.first_order_ci;
            assert!(
                lo <= first[i] && first[i] <= hi && hi - lo < 0.1,
                "S{}: [{lo}, {hi}]",
                i + 1
            );
            let (lo, hi) = index.total_ci;
            assert!(
                lo <= total[i] && total[i] <= hi && hi - lo < 0.1,
                "ST{}: [{lo}, {hi}]",
                i + 1
            );
        }
        eprintln!("ishigami N = {samples}: {found:#?}");
    }

    #[test]
    fn linear() {
        // f = Σ c_i x_i with x_i uniform on [0, 1] and independent: V_i = c_i²/12, no
        // interactions, so S_i = ST_i = c_i² / Σ c_k²; with N = 4096 points of the Sobol
        // sequence the estimates err by about 1e-3, a tenth of the tolerance
        let c = [1.0, 2.0, 3.0, 0.0];
        let sum: f64 = c.iter().map(|c| c * c).sum();
        let found = estimate(4, 1 << 12, &[(0.0, 1.0); 4], |x| {
            x.iter().zip(&c).map(|(x, c)| x * c).sum()
        });
        for (i, index) in found.iter().enumerate() {
            let exact = c[i] * c[i] / sum;
            assert!(
                (index.first_order - exact).abs() < 0.01,
                "S{}: {index:?}",
                i + 1
            );
            assert!((index.total - exact).abs() < 0.01, "ST{}: {index:?}", i + 1);
        }
        // a parameter that does nothing has exactly zero indices
        assert_eq!(found[3].first_order, 0.0);
        assert_eq!(found[3].total, 0.0);
    }

    #[test]
    fn constant_and_determinism() {
        let design = Design::new(2, 8).unwrap();
        let outputs = Outputs::from_runs(&design, &[4.0; 32]);
        assert_eq!(
            indices(&outputs, &Bootstrap::default()),
            Err(Unavailable::Constant)
        );
        let values: Vec<f64> = design
            .unit_points()
            .iter()
            .map(|x| x[0] + x[1] * x[1])
            .collect();
        let outputs = Outputs::from_runs(&design, &values);
        let one = indices(&outputs, &Bootstrap::default()).unwrap();
        let two = indices(&outputs, &Bootstrap::default()).unwrap();
        assert_eq!(one, two);
    }

    #[test]
    fn splitmix_reference() {
        // Vigna's splitmix64.c from seed 1234567
        let mut rng = SplitMix64::new(1_234_567);
        assert_eq!(rng.next_u64(), 6_457_827_717_110_365_317);
        assert_eq!(rng.next_u64(), 3_203_168_211_198_807_973);
    }
}
