//! Seeded, portable random generators and the derivation of per-trial seeds.
//!
//! Every random draw of a trial comes from a generator the trial owns, seeded from the sweep seed
//! and the trial's coordinates, never from thread scheduling (ARCHITECTURE.md, Cross-cutting concerns). ChaCha8 is
//! portable: the same seed gives the same stream on every platform and `rand` version we pin.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The generator type every trial uses.
pub type TrialRng = ChaCha8Rng;

/// A generator seeded with `seed`.
pub fn rng_from_seed(seed: u64) -> TrialRng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A stable 64-bit seed derived from a base seed and a list of labels (FNV-1a then SplitMix64).
///
/// Stable across platforms and Rust versions, unlike `std`'s `DefaultHasher`.
pub fn derive_seed(base: u64, labels: &[&str]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ splitmix64(base);
    for label in labels {
        for &byte in label.as_bytes() {
            h ^= byte as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        // A separator so that ("ab", "c") and ("a", "bc") differ.
        h ^= 0xff;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    splitmix64(h)
}

fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn derived_seeds_are_stable_and_distinct() {
        let a = derive_seed(7, &["serial-4", "uniform", "maxce", "0"]);
        assert_eq!(a, derive_seed(7, &["serial-4", "uniform", "maxce", "0"]));
        assert_ne!(a, derive_seed(7, &["serial-4", "uniform", "maxce", "1"]));
        assert_ne!(a, derive_seed(8, &["serial-4", "uniform", "maxce", "0"]));
        assert_ne!(derive_seed(0, &["ab", "c"]), derive_seed(0, &["a", "bc"]));
    }

    #[test]
    fn same_seed_same_stream() {
        let mut x = rng_from_seed(42);
        let mut y = rng_from_seed(42);
        let xs: Vec<u64> = (0..5).map(|_| x.gen()).collect();
        let ys: Vec<u64> = (0..5).map(|_| y.gen()).collect();
        assert_eq!(xs, ys);
    }
}
