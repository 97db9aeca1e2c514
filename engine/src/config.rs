//! The configuration: each joint's position seen only as the limit it is nearest to.
//!
//! docs/model.md §1: `c_j ∈ {0 = closed, 1 = open}`. A configuration is a bit set. Boxes of up to
//! 64 joints — every shipped one — keep it in one machine word, so the belief's hot paths (cell
//! lookup, hypothetical steps) read and flip it without touching memory. Larger boxes use a
//! shared slice of words: cloning one is a reference-count increment, and only `flipped`/`with`
//! allocate.

use std::cmp::Ordering;
use std::fmt;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

/// Bytes of belief state one trial needs per squared joint count: every joint has `N + 1`
/// hypotheses, each with a prior, a log weight, a log posterior, a posterior (32 bytes) and two
/// Beta cells of counts with their cached predictive and its logarithms (64 bytes), with room
/// for the hypothesis list and the look-ahead's scratch (a test in `belief` checks the figure
/// against [`crate::belief::Belief::heap_bytes`]).
pub const BELIEF_BYTES_PER_JOINT_SQUARED: usize = 112;

/// The memory one trial's belief may take: the largest box is the one whose belief fits.
pub const BELIEF_MEMORY_BUDGET: usize = 4 << 30;

/// Most joints a lockbox may have: as many as a belief of [`BELIEF_MEMORY_BUDGET`] bytes holds
/// (6,192 joints).
pub const MAX_JOINTS: usize = max_joints_for(BELIEF_MEMORY_BUDGET);

/// The largest `n` with `BELIEF_BYTES_PER_JOINT_SQUARED · n² ≤ bytes`.
pub const fn max_joints_for(bytes: usize) -> usize {
    let mut n = 1usize;
    while BELIEF_BYTES_PER_JOINT_SQUARED * (n + 1) * (n + 1) <= bytes {
        n += 1;
    }
    n
}

/// A configuration `c ∈ {0,1}^N`: bit `j` set means joint `j` is nearest its open limit.
///
/// Joints beyond the stored words are closed, so two configurations that differ only in how
/// many all-zero words they carry are equal (and hash and order alike).
#[derive(Clone, Default)]
pub struct Config(Bits);

#[derive(Clone)]
enum Bits {
    /// Joints 0…63.
    Word(u64),
    /// Joints 0…64·len−1, word `w` holding joints 64w…64w+63; never shorter than two words.
    Words(Arc<[u64]>),
}

impl Default for Bits {
    fn default() -> Bits {
        Bits::Word(0)
    }
}

impl Config {
    /// The configuration with every joint closed.
    pub const CLOSED: Config = Config(Bits::Word(0));

    /// The configuration of joints 0…63 whose open joints are the set bits of `bits`.
    pub const fn from_word(bits: u64) -> Config {
        Config(Bits::Word(bits))
    }

    /// Builds a configuration from per-joint open flags.
    pub fn from_open(open: impl IntoIterator<Item = bool>) -> Config {
        // Joints 0…63 in one word, without allocating; a slice only for larger boxes.
        let mut first = 0u64;
        let mut more: Vec<u64> = Vec::new();
        for (j, is_open) in open.into_iter().enumerate() {
            if j < 64 {
                first |= (is_open as u64) << j;
            } else {
                if j % 64 == 0 {
                    more.push(0);
                }
                more[j / 64 - 1] |= (is_open as u64) << (j % 64);
            }
        }
        if more.iter().all(|&w| w == 0) {
            return Config(Bits::Word(first));
        }
        more.insert(0, first);
        Config::from_words(more)
    }

    /// The configuration whose word `w` holds joints 64w…64w+63.
    fn from_words(mut words: Vec<u64>) -> Config {
        while words.len() > 1 && words.last() == Some(&0) {
            words.pop();
        }
        match words.as_slice() {
            [] => Config::CLOSED,
            [word] => Config(Bits::Word(*word)),
            _ => Config(Bits::Words(words.into())),
        }
    }

    /// The stored words, joint 0 in bit 0 of the first.
    #[inline]
    fn words(&self) -> &[u64] {
        match &self.0 {
            Bits::Word(word) => std::slice::from_ref(word),
            Bits::Words(words) => words,
        }
    }

    /// The stored words without trailing all-zero ones: what equality, hashing and order read.
    fn significant_words(&self) -> &[u64] {
        let words = self.words();
        let len = words
            .iter()
            .rposition(|&w| w != 0)
            .map_or(0, |last| last + 1);
        &words[..len]
    }

    /// The configuration of joints 0…63 as one word, or `None` when a joint beyond 63 is open.
    pub fn as_word(&self) -> Option<u64> {
        match self.significant_words() {
            [] => Some(0),
            [word] => Some(*word),
            _ => None,
        }
    }

    /// Whether joint `j` is open (`c_j = 1`).
    #[inline]
    pub fn is_open(&self, j: usize) -> bool {
        self.bit(j) == 1
    }

    /// `c_j` as 0 or 1.
    #[inline]
    pub fn bit(&self, j: usize) -> usize {
        match &self.0 {
            Bits::Word(word) => {
                if j < 64 {
                    (word >> j & 1) as usize
                } else {
                    0
                }
            }
            Bits::Words(words) => words
                .get(j / 64)
                .map_or(0, |w| (w >> (j % 64) & 1) as usize),
        }
    }

    /// This configuration with joint `j` moved to its other limit.
    #[inline]
    pub fn flipped(&self, j: usize) -> Config {
        match &self.0 {
            Bits::Word(word) if j < 64 => Config(Bits::Word(word ^ (1 << j))),
            _ => self.with(j, !self.is_open(j)),
        }
    }

    /// This configuration with joint `j` set open or closed.
    #[inline]
    pub fn with(&self, j: usize, open: bool) -> Config {
        match &self.0 {
            Bits::Word(word) if j < 64 => Config(Bits::Word(if open {
                word | (1 << j)
            } else {
                word & !(1 << j)
            })),
            _ => {
                let mut words = self.words().to_vec();
                if words.len() <= j / 64 {
                    words.resize(j / 64 + 1, 0);
                }
                if open {
                    words[j / 64] |= 1 << (j % 64);
                } else {
                    words[j / 64] &= !(1 << (j % 64));
                }
                Config::from_words(words)
            }
        }
    }

    /// The joints open in `self` or in `other`.
    #[inline]
    pub fn union(&self, other: &Config) -> Config {
        match (&self.0, &other.0) {
            (Bits::Word(a), Bits::Word(b)) => Config(Bits::Word(a | b)),
            _ => self.zip_words(other, |a, b| a | b),
        }
    }

    /// The joints open in both `self` and `other`.
    #[inline]
    pub fn intersection(&self, other: &Config) -> Config {
        match (&self.0, &other.0) {
            (Bits::Word(a), Bits::Word(b)) => Config(Bits::Word(a & b)),
            _ => self.zip_words(other, |a, b| a & b),
        }
    }

    /// Word-wise `op` of two configurations of any sizes (missing words are zero).
    fn zip_words(&self, other: &Config, op: impl Fn(u64, u64) -> u64) -> Config {
        let (a, b) = (self.words(), other.words());
        let word = |w: usize| {
            op(
                a.get(w).copied().unwrap_or(0),
                b.get(w).copied().unwrap_or(0),
            )
        };
        Config::from_words((0..a.len().max(b.len())).map(word).collect())
    }

    /// Whether every joint open in `self` is open in `other`.
    pub fn is_subset_of(&self, other: &Config) -> bool {
        let b = other.words();
        self.words()
            .iter()
            .enumerate()
            .all(|(w, &a)| a & !b.get(w).copied().unwrap_or(0) == 0)
    }

    /// The open joints, ascending.
    pub fn open_joints(&self) -> impl Iterator<Item = usize> + '_ {
        self.words().iter().enumerate().flat_map(|(w, &word)| {
            (0..64)
                .filter(move |b| word >> b & 1 == 1)
                .map(move |b| 64 * w + b)
        })
    }

    /// The bits of the first `n` joints as a string of `0`/`1`, joint 0 first.
    pub fn to_bits(&self, n: usize) -> String {
        (0..n)
            .map(|j| if self.is_open(j) { '1' } else { '0' })
            .collect()
    }
}

impl PartialEq for Config {
    #[inline]
    fn eq(&self, other: &Config) -> bool {
        match (&self.0, &other.0) {
            (Bits::Word(a), Bits::Word(b)) => a == b,
            _ => self.significant_words() == other.significant_words(),
        }
    }
}

impl Eq for Config {}

impl Hash for Config {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.significant_words().hash(state);
    }
}

impl Ord for Config {
    /// Ordered as unsigned binary numbers, joint 0 the least significant bit.
    fn cmp(&self, other: &Config) -> Ordering {
        let (a, b) = (self.significant_words(), other.significant_words());
        a.len()
            .cmp(&b.len())
            .then_with(|| a.iter().rev().cmp(b.iter().rev()))
    }
}

impl PartialOrd for Config {
    fn partial_cmp(&self, other: &Config) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl fmt::Debug for Config {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.as_word() {
            Some(word) => write!(f, "Config({word:#b})"),
            None => write!(
                f,
                "Config(open: {:?})",
                self.open_joints().collect::<Vec<_>>()
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::hash_map::DefaultHasher;

    fn hash_of(c: &Config) -> u64 {
        let mut h = DefaultHasher::new();
        c.hash(&mut h);
        h.finish()
    }

    #[test]
    fn flips_and_reads_bits() {
        let c = Config::from_open([true, false, true]);
        assert_eq!(c.as_word(), Some(0b101));
        assert!(c.is_open(0) && !c.is_open(1) && c.is_open(2));
        assert_eq!(c.flipped(1).as_word(), Some(0b111));
        assert_eq!(c.with(0, false).as_word(), Some(0b100));
        assert_eq!(c.to_bits(4), "1010");
    }

    #[test]
    fn holds_joints_beyond_sixty_four() {
        let n = 200;
        let c = Config::from_open((0..n).map(|j| j % 3 == 0));
        for j in 0..n {
            assert_eq!(c.is_open(j), j % 3 == 0, "joint {j}");
        }
        assert!(!c.is_open(5000), "joints past the stored words are closed");
        let flipped = c.flipped(199);
        assert!(!c.is_open(199) && flipped.is_open(198) && flipped.is_open(199));
        assert_eq!(flipped.flipped(199), c);
        assert_eq!(
            c.open_joints().count(),
            (0..n).filter(|j| j % 3 == 0).count()
        );
        assert_eq!(c.as_word(), None);
    }

    #[test]
    fn equality_ignores_how_many_closed_words_are_stored() {
        // Opening and closing joint 130 leaves three words, the last ones zero.
        let small = Config::from_word(0b1011);
        let round_trip = small.flipped(130).flipped(130);
        assert_eq!(round_trip, small);
        assert_eq!(hash_of(&round_trip), hash_of(&small));
        assert_eq!(round_trip.cmp(&small), Ordering::Equal);
        let padded = Config::from_open((0..150).map(|j| j < 4 && j != 2));
        assert_eq!(padded, small);
        assert_eq!(hash_of(&padded), hash_of(&small));
    }

    #[test]
    fn orders_as_binary_numbers() {
        let low = Config::from_word(u64::MAX);
        let high = Config::CLOSED.flipped(64);
        assert!(low < high);
        assert!(Config::from_word(2) > Config::from_word(1));
        assert!(high.flipped(0) > high);
    }

    #[test]
    fn set_operations_mix_sizes() {
        let a = Config::from_word(0b0110);
        let b = Config::CLOSED.flipped(100).flipped(1);
        assert_eq!(a.union(&b), a.flipped(100));
        assert_eq!(a.intersection(&b), Config::from_word(0b0010));
        assert!(Config::from_word(0b0010).is_subset_of(&a));
        assert!(!b.is_subset_of(&a));
        assert!(b.is_subset_of(&a.union(&b)));
    }

    #[test]
    fn the_joint_limit_is_what_the_memory_budget_holds() {
        assert_eq!(MAX_JOINTS, 6_192);
        let bytes = |n: usize| BELIEF_BYTES_PER_JOINT_SQUARED * n * n;
        assert!(bytes(MAX_JOINTS) <= BELIEF_MEMORY_BUDGET);
        assert!(bytes(MAX_JOINTS + 1) > BELIEF_MEMORY_BUDGET);
    }
}
