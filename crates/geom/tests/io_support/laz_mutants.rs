//! Seeded mutants of a LAZ file for the LAZ fuzz corpus (`tests/io_laz_fuzz.rs` and the long
//! mode `examples/laz_fuzz.rs`).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Mutant `case` of `seed` (deterministic): random byte flips, 16/32/64-bit fields overwritten
/// with extreme values (the counts and offsets the decoder trusts), truncation, or a spliced
/// copy of a stretch of the file.
pub fn mutant(seed: &[u8], case: u64) -> Vec<u8> {
    let mut rng = ChaCha8Rng::seed_from_u64(case);
    let mut b = seed.to_vec();
    for _ in 0..rng.random_range(1..=4u32) {
        let n = b.len().max(1);
        match rng.random_range(0..5u32) {
            0 => {
                for _ in 0..rng.random_range(1..=8u32) {
                    let i = rng.random_range(0..n);
                    if let Some(x) = b.get_mut(i) {
                        *x ^= 1 << rng.random_range(0..8u32);
                    }
                }
            }
            1 => {
                let width = [2usize, 4, 8][rng.random_range(0..3usize)];
                let value: u64 = match rng.random_range(0..4u32) {
                    0 => 0,
                    1 => u64::MAX,
                    2 => 1 << rng.random_range(0..64u32),
                    _ => rng.random(),
                };
                let i = rng.random_range(0..n);
                for (k, byte) in value.to_le_bytes()[..width].iter().enumerate() {
                    if let Some(x) = b.get_mut(i + k) {
                        *x = *byte;
                    }
                }
            }
            2 => b.truncate(rng.random_range(0..n)),
            3 => {
                let (from, to) = (rng.random_range(0..n), rng.random_range(0..n));
                let len = rng
                    .random_range(1..=64usize)
                    .min(b.len().saturating_sub(from.max(to)));
                let piece = b[from..from + len].to_vec();
                b[to..to + len].copy_from_slice(&piece);
            }
            _ => {
                let i = rng.random_range(0..n);
                if i < b.len() {
                    b[i] = rng.random();
                }
            }
        }
    }
    b
}
