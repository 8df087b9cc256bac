//! Fields of a fixed number of numbers, read so that any other length is refused, not cut.
//!
//! serde reads `[f64; N]` from the first `N` elements of a TOML array and ignores the rest; every
//! fixed-size field of a configuration or layout file is read with one of these instead
//! (`#[serde(deserialize_with = "fixed::array")]`), so `[0.1, 0.9, 5]` for a range is refused with
//! the expected and the given length (the TOML error names the line and shows the field). They
//! read what serde writes for `[f64; N]` (a tuple of `N`), so binary formats are unchanged.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{
    Deserialize, DeserializeSeed, Deserializer, Error, IgnoredAny, SeqAccess, Visitor,
};

/// Reads `[f64; N]`; `entry` is the index of the array in a list, for messages.
struct Exact<const N: usize> {
    entry: Option<usize>,
}

impl<const N: usize> Exact<N> {
    fn refuse<E: Error>(&self, given: usize) -> E {
        let entry = self.entry.map_or(String::new(), |k| format!("entry {k}: "));
        E::custom(format!(
            "{entry}invalid length {given}, expected an array of exactly {N} numbers"
        ))
    }
}

impl<'de, const N: usize> Visitor<'de> for Exact<N> {
    type Value = [f64; N];

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "an array of exactly {N} numbers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
        let mut out = [0.0; N];
        for (k, x) in out.iter_mut().enumerate() {
            *x = seq.next_element()?.ok_or_else(|| self.refuse(k))?;
        }
        let mut given = N;
        while seq.next_element::<IgnoredAny>()?.is_some() {
            given += 1;
        }
        if given != N {
            return Err(self.refuse(given));
        }
        Ok(out)
    }
}

/// Exactly `N` numbers.
pub fn array<'de, D, const N: usize>(d: D) -> Result<[f64; N], D::Error>
where
    D: Deserializer<'de>,
{
    d.deserialize_tuple(N, Exact::<N> { entry: None })
}

/// One array of exactly `N` numbers, for [`option`] and [`arrays`].
struct One<const N: usize>([f64; N]);

impl<'de, const N: usize> Deserialize<'de> for One<N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        array(d).map(One)
    }
}

/// Exactly `N` numbers, or nothing (the field left out).
pub fn option<'de, D, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error>
where
    D: Deserializer<'de>,
{
    Ok(Option::<One<N>>::deserialize(d)?.map(|o| o.0))
}

/// Entry `.0` of a list, for [`arrays`].
struct Entry<const N: usize>(usize);

impl<'de, const N: usize> DeserializeSeed<'de> for Entry<N> {
    type Value = [f64; N];

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<[f64; N], D::Error> {
        d.deserialize_tuple(
            N,
            Exact::<N> {
                entry: Some(self.0),
            },
        )
    }
}

/// A list of entries of exactly `N` numbers each: a refusal names the entry.
pub fn arrays<'de, D, const N: usize>(d: D) -> Result<Vec<[f64; N]>, D::Error>
where
    D: Deserializer<'de>,
{
    struct List<const N: usize>(PhantomData<[f64; N]>);
    impl<'de, const N: usize> Visitor<'de> for List<N> {
        type Value = Vec<[f64; N]>;

        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "a list of arrays of exactly {N} numbers")
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
            let mut out = Vec::new();
            while let Some(x) = seq.next_element_seed(Entry::<N>(out.len()))? {
                out.push(x);
            }
            Ok(out)
        }
    }
    d.deserialize_seq(List::<N>(PhantomData))
}
