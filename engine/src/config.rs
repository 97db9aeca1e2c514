//! The configuration: each joint's position seen only as the limit it is nearest to.
//!
//! docs/model.md §1: `c_j ∈ {0 = closed, 1 = open}`. A configuration is a bit set. Boxes of up to
//! 64 joints — every shipped one — keep it in one machine word, so the belief's hot paths (cell
//! lookup, hypothetical steps) read and flip it without touching memory. Joints from 64 on go in
//! a shared slice of further words beside that first word: cloning one is a reference-count
//! increment, and only `flipped`/`with` of a joint past 63 allocate. (The first word is a plain
//! field rather than one arm of an enum: reading bit `j < 64` then needs no test of which arm,
//! which kept the ≤ 64 case as fast as the single-word type it replaced.)

use std::cmp::Ordering;
use std::fmt;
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
/// Joints 0…63 live in `first`, read with one shift and no other branch than `j < 64`; joints
/// from 64 on live in `rest`, which is `None` while they are all closed (every shipped box) and
/// otherwise never ends in an all-zero word. That normal form makes equality, hashing and order
/// plain field comparisons.
#[derive(Clone, Default, PartialEq, Eq, Hash)]
pub struct Config {
    /// Joints 0…63, joint `j` in bit `j`.
    first: u64,
    /// Joints 64…, word `w` holding joints 64(w+1)…64(w+1)+63; its last word is not zero.
    rest: Option<Arc<[u64]>>,
}

impl Config {
    /// The configuration with every joint closed.
    pub const CLOSED: Config = Config::from_word(0);

    /// The configuration of joints 0…63 whose open joints are the set bits of `bits`.
    pub const fn from_word(bits: u64) -> Config {
        Config {
            first: bits,
            rest: None,
        }
    }

    /// Builds a configuration from per-joint open flags.
    pub fn from_open(open: impl IntoIterator<Item = bool>) -> Config {
        // Joints 0…63 in one word, without allocating; a slice only for larger boxes.
        let mut first = 0u64;
        let mut rest: Vec<u64> = Vec::new();
        for (j, is_open) in open.into_iter().enumerate() {
            if j < 64 {
                first |= (is_open as u64) << j;
            } else {
                if j % 64 == 0 {
                    rest.push(0);
                }
                rest[j / 64 - 1] |= (is_open as u64) << (j % 64);
            }
        }
        Config::from_parts(first, rest)
    }

    /// The configuration of `first` and the words after it, in normal form.
    fn from_parts(first: u64, mut rest: Vec<u64>) -> Config {
        while rest.last() == Some(&0) {
            rest.pop();
        }
        Config {
            first,
            rest: (!rest.is_empty()).then(|| rest.into()),
        }
    }

    /// The words after the first (empty while joints 64… are closed).
    #[inline]
    fn rest(&self) -> &[u64] {
        self.rest.as_deref().unwrap_or(&[])
    }

    /// Word `w` (joints 64w…64w+63); zero past the stored ones.
    #[inline]
    fn word(&self, w: usize) -> u64 {
        if w == 0 {
            self.first
        } else {
            self.rest().get(w - 1).copied().unwrap_or(0)
        }
    }

    /// How many words are stored, the first included.
    fn len_words(&self) -> usize {
        1 + self.rest().len()
    }

    /// The configuration of joints 0…63 as one word, or `None` when a joint beyond 63 is open.
    pub fn as_word(&self) -> Option<u64> {
        self.rest.is_none().then_some(self.first)
    }

    /// Whether joint `j` is open (`c_j = 1`).
    #[inline]
    pub fn is_open(&self, j: usize) -> bool {
        self.bit(j) == 1
    }

    /// `c_j` as 0 or 1.
    #[inline]
    pub fn bit(&self, j: usize) -> usize {
        if j < 64 {
            (self.first >> j & 1) as usize
        } else {
            (self.word(j / 64) >> (j % 64) & 1) as usize
        }
    }

    /// This configuration with joint `j` moved to its other limit.
    #[inline]
    pub fn flipped(&self, j: usize) -> Config {
        if j < 64 {
            Config {
                first: self.first ^ (1 << j),
                rest: self.rest.clone(),
            }
        } else {
            self.with(j, !self.is_open(j))
        }
    }

    /// This configuration with joint `j` set open or closed.
    #[inline]
    pub fn with(&self, j: usize, open: bool) -> Config {
        if j < 64 {
            let first = if open {
                self.first | (1 << j)
            } else {
                self.first & !(1 << j)
            };
            return Config {
                first,
                rest: self.rest.clone(),
            };
        }
        let mut rest = self.rest().to_vec();
        let w = j / 64 - 1;
        if rest.len() <= w {
            rest.resize(w + 1, 0);
        }
        if open {
            rest[w] |= 1 << (j % 64);
        } else {
            rest[w] &= !(1 << (j % 64));
        }
        Config::from_parts(self.first, rest)
    }

    /// The joints open in `self` or in `other`.
    #[inline]
    pub fn union(&self, other: &Config) -> Config {
        self.zip_words(other, |a, b| a | b)
    }

    /// The joints open in both `self` and `other`.
    #[inline]
    pub fn intersection(&self, other: &Config) -> Config {
        self.zip_words(other, |a, b| a & b)
    }

    /// Word-wise `op` of two configurations of any sizes (missing words are zero).
    #[inline]
    fn zip_words(&self, other: &Config, op: impl Fn(u64, u64) -> u64) -> Config {
        let first = op(self.first, other.first);
        if self.rest.is_none() && other.rest.is_none() {
            return Config::from_word(first);
        }
        let len = self.len_words().max(other.len_words());
        let rest = (1..len).map(|w| op(self.word(w), other.word(w))).collect();
        Config::from_parts(first, rest)
    }

    /// Whether every joint open in `self` is open in `other`.
    pub fn is_subset_of(&self, other: &Config) -> bool {
        (0..self.len_words()).all(|w| self.word(w) & !other.word(w) == 0)
    }

    /// The open joints, ascending.
    pub fn open_joints(&self) -> impl Iterator<Item = usize> + '_ {
        std::iter::once(self.first)
            .chain(self.rest().iter().copied())
            .enumerate()
            .flat_map(|(w, word)| {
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

impl Ord for Config {
    /// Ordered as unsigned binary numbers, joint 0 the least significant bit.
    fn cmp(&self, other: &Config) -> Ordering {
        // In normal form a longer configuration has a higher open joint, so is larger.
        let (a, b) = (self.rest(), other.rest());
        a.len()
            .cmp(&b.len())
            .then_with(|| a.iter().rev().cmp(b.iter().rev()))
            .then_with(|| self.first.cmp(&other.first))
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
    use std::hash::{Hash, Hasher};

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
