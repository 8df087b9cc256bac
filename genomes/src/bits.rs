use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::Genome;

/// A fixed-length string of bits packed into `u64` words.
///
/// Bits beyond [`BitString::len`] in the last word are always zero, so counting ones over the
/// words counts exactly the string's ones.
#[derive(Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct BitString {
    len: usize,
    words: Vec<u64>,
}

/// `clone_from` reuses the target's buffer (the GA copies parents into last generation's
/// genomes this way, allocating nothing).
impl Clone for BitString {
    fn clone(&self) -> Self {
        Self {
            len: self.len,
            words: self.words.clone(),
        }
    }
    fn clone_from(&mut self, source: &Self) {
        self.len = source.len;
        self.words.clone_from(&source.words);
    }
}

impl BitString {
    /// A string of `len` zero bits.
    pub fn zeros(len: usize) -> Self {
        Self {
            len,
            words: vec![0; len.div_ceil(64)],
        }
    }

    /// A string of `len` bits, each drawn Bernoulli(0.5).
    pub fn random<R: Rng + ?Sized>(len: usize, rng: &mut R) -> Self {
        let mut s = Self::zeros(len);
        for w in &mut s.words {
            *w = rng.next_u64();
        }
        s.clear_padding();
        s
    }

    /// Builds a string from booleans.
    pub fn from_bools(bits: &[bool]) -> Self {
        let mut s = Self::zeros(bits.len());
        for (i, &b) in bits.iter().enumerate() {
            s.set(i, b);
        }
        s
    }

    /// Number of bits.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when the string holds no bits.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The packed words, least significant bit first; padding bits are zero.
    pub fn words(&self) -> &[u64] {
        &self.words
    }

    /// Bit `i`. Panics if `i >= len` (a programming error, not a user input).
    pub fn get(&self, i: usize) -> bool {
        assert!(i < self.len, "bit index {i} out of range {}", self.len);
        (self.words[i / 64] >> (i % 64)) & 1 == 1
    }

    /// Sets bit `i` to `value`.
    pub fn set(&mut self, i: usize, value: bool) {
        assert!(i < self.len, "bit index {i} out of range {}", self.len);
        let m = 1u64 << (i % 64);
        if value {
            self.words[i / 64] |= m;
        } else {
            self.words[i / 64] &= !m;
        }
    }

    /// Flips bit `i`.
    pub fn flip(&mut self, i: usize) {
        assert!(i < self.len, "bit index {i} out of range {}", self.len);
        self.words[i / 64] ^= 1u64 << (i % 64);
    }

    /// Number of one bits.
    pub fn count_ones(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Swaps the bits in `[from, to)` between `self` and `other` (equal lengths).
    pub fn swap_range(&mut self, other: &mut Self, from: usize, to: usize) {
        assert_eq!(self.len, other.len, "swap_range needs equal lengths");
        assert!(from <= to && to <= self.len);
        if from == to {
            return;
        }
        let (w0, w1) = (from / 64, (to - 1) / 64);
        for w in w0..=w1 {
            let lo = if w == w0 { from % 64 } else { 0 };
            let hi = if w == w1 { (to - 1) % 64 + 1 } else { 64 };
            let mask = if hi - lo == 64 {
                u64::MAX
            } else {
                ((1u64 << (hi - lo)) - 1) << lo
            };
            let diff = (self.words[w] ^ other.words[w]) & mask;
            self.words[w] ^= diff;
            other.words[w] ^= diff;
        }
    }

    fn clear_padding(&mut self) {
        let r = self.len % 64;
        if r != 0
            && let Some(last) = self.words.last_mut()
        {
            *last &= (1u64 << r) - 1;
        }
    }
}

/// An arena sees the packed words (padding bits are zero).
impl Genome for BitString {
    type Phenotype = [u64];
    fn phenotype(&self) -> &[u64] {
        &self.words
    }
}

impl std::fmt::Display for BitString {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for i in 0..self.len {
            f.write_str(if self.get(i) { "1" } else { "0" })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swap_range_matches_bitwise_definition() {
        let a0: Vec<bool> = (0..150).map(|i| i % 3 == 0).collect();
        let b0: Vec<bool> = (0..150).map(|i| i % 5 == 0).collect();
        for (from, to) in [
            (0, 150),
            (1, 149),
            (63, 65),
            (64, 128),
            (10, 10),
            (100, 150),
        ] {
            let mut a = BitString::from_bools(&a0);
            let mut b = BitString::from_bools(&b0);
            a.swap_range(&mut b, from, to);
            for i in 0..150 {
                let inside = (from..to).contains(&i);
                assert_eq!(a.get(i), if inside { b0[i] } else { a0[i] }, "bit {i}");
                assert_eq!(b.get(i), if inside { a0[i] } else { b0[i] }, "bit {i}");
            }
        }
    }

    #[test]
    fn padding_stays_zero() {
        use rand::SeedableRng;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        let s = BitString::random(70, &mut rng);
        assert_eq!(s.words()[1] >> 6, 0);
        assert_eq!(s.count_ones(), (0..70).filter(|&i| s.get(i)).count());
    }
}
