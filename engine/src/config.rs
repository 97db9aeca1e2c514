//! The configuration: each joint's position seen only as the limit it is nearest to.
//!
//! docs/model.md §1: `c_j ∈ {0 = closed, 1 = open}`. A configuration is a bit set so that the belief's hot
//! paths (cell lookup, hypothetical steps) copy it for free.

use std::fmt;

/// Most joints a lockbox may have: one bit each in a `u64`.
pub const MAX_JOINTS: usize = 64;

/// A configuration `c ∈ {0,1}^N`: bit `j` set means joint `j` is nearest its open limit.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Config(pub u64);

impl Config {
    /// The configuration with every joint closed.
    pub const CLOSED: Config = Config(0);

    /// Builds a configuration from per-joint open flags.
    pub fn from_open(open: impl IntoIterator<Item = bool>) -> Config {
        let mut bits = 0u64;
        for (j, is_open) in open.into_iter().enumerate() {
            if is_open {
                bits |= 1 << j;
            }
        }
        Config(bits)
    }

    /// Whether joint `j` is open (`c_j = 1`).
    #[inline]
    pub fn is_open(self, j: usize) -> bool {
        self.0 >> j & 1 == 1
    }

    /// `c_j` as 0 or 1.
    #[inline]
    pub fn bit(self, j: usize) -> usize {
        (self.0 >> j & 1) as usize
    }

    /// This configuration with joint `j` moved to its other limit.
    #[inline]
    pub fn flipped(self, j: usize) -> Config {
        Config(self.0 ^ (1 << j))
    }

    /// This configuration with joint `j` set open or closed.
    #[inline]
    pub fn with(self, j: usize, open: bool) -> Config {
        if open {
            Config(self.0 | (1 << j))
        } else {
            Config(self.0 & !(1 << j))
        }
    }

    /// The joints open in `self` or in `other`.
    #[inline]
    pub fn union(self, other: Config) -> Config {
        Config(self.0 | other.0)
    }

    /// The bits of the first `n` joints as a string of `0`/`1`, joint 0 first.
    pub fn to_bits(self, n: usize) -> String {
        (0..n)
            .map(|j| if self.is_open(j) { '1' } else { '0' })
            .collect()
    }
}

impl fmt::Debug for Config {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Config({:#b})", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flips_and_reads_bits() {
        let c = Config::from_open([true, false, true]);
        assert_eq!(c.0, 0b101);
        assert!(c.is_open(0) && !c.is_open(1) && c.is_open(2));
        assert_eq!(c.flipped(1).0, 0b111);
        assert_eq!(c.with(0, false).0, 0b100);
        assert_eq!(c.to_bits(4), "1010");
    }
}
