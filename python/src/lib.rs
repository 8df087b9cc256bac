//! animat from Python: the extension module `animat._animat` of the Python package `animat`
//! (built by maturin with the cargo feature `python`; see `python/pyproject.toml`).
//!
//! The bindings call the library's public API: the driver's run folders (`run`, `resume`,
//! `inspect`) through the registry of built-in systems, the fuzzy engine
//! ([`animat::fuzzy::FuzzySystem`]), TSK identification, and
//! [`animat::driver::optimize`] for a Python fitness scored a whole generation per call (a
//! batched arena). What needs no Python (how errors map to the Python exception classes, how
//! bit strings are unpacked for numpy) is here, and is tested without Python.

pub mod errors;

#[cfg(feature = "python")]
#[allow(unsafe_code)]
mod py;

/// Writes the first `length` bits of the packed bit string `words` (64 bits a word, the first
/// bit the lowest of the first word) into `out` as 0s and 1s.
pub fn unpack_bits(words: &[u64], length: usize, out: &mut [u8]) {
    for (i, o) in out.iter_mut().take(length).enumerate() {
        *o = ((words[i / 64] >> (i % 64)) & 1) as u8;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bits_unpack_lowest_first_across_words() {
        let words = [0b1011u64, 1 << 1];
        let mut out = [9u8; 66];
        unpack_bits(&words, 66, &mut out);
        assert_eq!(&out[..4], &[1, 1, 0, 1]);
        assert!(out[4..64].iter().all(|&b| b == 0));
        assert_eq!(&out[64..], &[0, 1]);
    }
}
