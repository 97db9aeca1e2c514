//! Seeded bootstrap: a small portable generator and percentile intervals.
//!
//! The report must be byte-identical when rerun, so every resample is drawn from a generator
//! seeded by the name of what it estimates (`median|uniform|maxce`), never by time or order:
//! adding a strategy to a report leaves every other strategy's interval as it was. The report
//! crate reads results files only (never the engine and its generators), so it carries its
//! own generator: SplitMix64 (Steele, Lea & Flood 2014), ten lines and the same bits on
//! every platform.

/// Resamples per interval: the percentile bounds then move by well under a step between seeds.
pub const RESAMPLES: usize = 2000;

/// SplitMix64: a 64-bit state, one addition and a mix per draw.
#[derive(Clone, Debug)]
pub struct Resampler {
    state: u64,
}

impl Resampler {
    /// A generator seeded by `label` (FNV-1a of its bytes), so the same label draws the same.
    pub fn for_label(label: &str) -> Resampler {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in label.bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        Resampler { state: h }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniform index in `0 … n−1` (`n ≥ 1`), by the multiply-shift map (bias below 2⁻⁵⁰
    /// for the sizes here).
    pub fn index(&mut self, n: usize) -> usize {
        ((u128::from(self.next_u64()) * n as u128) >> 64) as usize
    }

    /// `n` indices drawn with replacement from `0 … n−1`: one bootstrap resample.
    pub fn resample(&mut self, n: usize) -> Vec<usize> {
        (0..n).map(|_| self.index(n)).collect()
    }
}

/// The 95% percentile interval of bootstrap replicates: the order statistics with 2.5% of the
/// replicates strictly below the lower bound and 2.5% above the upper one (ranks ⌊0.025·B⌋ and
/// ⌈0.975·B⌉ − 1, no interpolation, so infinite replicates — a median that is "not opened" —
/// stay meaningful). `None` without replicates.
pub fn percentile_interval(mut replicates: Vec<f64>) -> Option<(f64, f64)> {
    if replicates.is_empty() {
        return None;
    }
    replicates.sort_by(f64::total_cmp);
    let b = replicates.len();
    let lo = (b as f64 * 0.025).floor() as usize;
    let hi = ((b as f64 * 0.975).ceil() as usize).clamp(1, b) - 1;
    Some((replicates[lo], replicates[hi]))
}

/// The percentile interval of `statistic` over [`RESAMPLES`] resamples of `n` items.
pub fn bootstrap_interval(
    label: &str,
    n: usize,
    mut statistic: impl FnMut(&[usize]) -> f64,
) -> Option<(f64, f64)> {
    if n == 0 {
        return None;
    }
    let mut rng = Resampler::for_label(label);
    let replicates = (0..RESAMPLES)
        .map(|_| statistic(&rng.resample(n)))
        .collect();
    percentile_interval(replicates)
}

/// The percentile interval of `statistic` over stratified resamples: each stratum (a
/// lockbox's trials) is resampled within itself, as rliable's stratified bootstrap does, so
/// that every replicate keeps every box and its number of trials. `sizes[s]` is stratum `s`'s
/// size; the statistic gets one index list per stratum.
pub fn stratified_interval(
    label: &str,
    sizes: &[usize],
    mut statistic: impl FnMut(&[Vec<usize>]) -> f64,
) -> Option<(f64, f64)> {
    if sizes.iter().all(|&n| n == 0) {
        return None;
    }
    let mut rng = Resampler::for_label(label);
    let replicates = (0..RESAMPLES)
        .map(|_| {
            let draw: Vec<Vec<usize>> = sizes.iter().map(|&n| rng.resample(n)).collect();
            statistic(&draw)
        })
        .collect();
    percentile_interval(replicates)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_generator_is_splitmix64() {
        // SplitMix64 from state 0: the published first outputs (Vigna's reference code).
        let mut r = Resampler { state: 0 };
        assert_eq!(r.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(r.next_u64(), 0x6e78_9e6a_a1b9_65f4);
        // The same label draws the same; another label other draws.
        let a: Vec<u64> = (0..4)
            .map(|_| Resampler::for_label("x").next_u64())
            .collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        assert_ne!(
            Resampler::for_label("x").next_u64(),
            Resampler::for_label("y").next_u64()
        );
    }

    #[test]
    fn indices_are_uniform_enough() {
        let mut r = Resampler::for_label("uniform");
        let mut counts = [0usize; 5];
        for _ in 0..50_000 {
            counts[r.index(5)] += 1;
        }
        // Each count is Binomial(50000, 0.2): sd ≈ 89; 5 sd either side.
        assert!(
            counts.iter().all(|&c| (9_555..=10_445).contains(&c)),
            "{counts:?}"
        );
    }

    #[test]
    fn percentile_ranks_by_hand() {
        // 2000 replicates 0 … 1999: the lower bound has 50 below it (rank 50), the upper 50
        // above it (rank 1949).
        let reps: Vec<f64> = (0..2000).rev().map(f64::from).collect();
        assert_eq!(percentile_interval(reps), Some((50.0, 1949.0)));
        // Forty replicates: ranks 1 and 38; an infinite replicate sorts last.
        let mut reps: Vec<f64> = (0..39).map(f64::from).collect();
        reps.push(f64::INFINITY);
        assert_eq!(percentile_interval(reps), Some((1.0, 38.0)));
        assert_eq!(percentile_interval(vec![3.0]), Some((3.0, 3.0)));
        assert_eq!(percentile_interval(Vec::new()), None);
    }

    #[test]
    fn a_constant_sample_has_a_point_interval_and_strata_stay_apart() {
        assert_eq!(bootstrap_interval("c", 7, |_| 4.0), Some((4.0, 4.0)));
        // Two strata of sizes 2 and 3: every replicate draws 2 and 3 indices within them.
        let iv = stratified_interval("s", &[2, 3], |draw| {
            assert_eq!((draw[0].len(), draw[1].len()), (2, 3));
            assert!(draw[0].iter().all(|&i| i < 2) && draw[1].iter().all(|&i| i < 3));
            1.0
        });
        assert_eq!(iv, Some((1.0, 1.0)));
    }
}
