//! Serde representations that keep every bit of an f64: the IEEE-754 bit pattern as 16 hex
//! digits (`"3ff0000000000000"` is 1.0). NaN and infinities survive, and no decimal parsing
//! can round. Used for the accumulators a job chunk stores for an exact merge.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Writes `x` as its bit pattern.
pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    format!("{:016x}", x.to_bits()).serialize(s)
}

/// Reads a bit pattern written by [`serialize`].
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let text = String::deserialize(d)?;
    parse(&text).map_err(serde::de::Error::custom)
}

/// The f64 of 16 hex digits.
fn parse(text: &str) -> Result<f64, String> {
    if text.len() != 16 || !text.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(format!(
            "`{text}` is not an f64 bit pattern (16 hex digits)"
        ));
    }
    u64::from_str_radix(text, 16)
        .map(f64::from_bits)
        .map_err(|e| format!("`{text}`: {e}"))
}

/// The same for an optional pair, as `null` or `["..", ".."]`.
pub mod pair {
    use super::*;

    /// Writes the pair's bit patterns.
    pub fn serialize<S: Serializer>(x: &Option<(f64, f64)>, s: S) -> Result<S::Ok, S::Error> {
        x.map(|(a, b)| {
            [
                format!("{:016x}", a.to_bits()),
                format!("{:016x}", b.to_bits()),
            ]
        })
        .serialize(s)
    }

    /// Reads a pair written by [`serialize`].
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<(f64, f64)>, D::Error> {
        match Option::<[String; 2]>::deserialize(d)? {
            None => Ok(None),
            Some([a, b]) => Ok(Some((
                parse(&a).map_err(serde::de::Error::custom)?,
                parse(&b).map_err(serde::de::Error::custom)?,
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
    struct S(#[serde(with = "super")] f64);

    #[test]
    fn every_bit_survives() {
        for x in [
            0.1,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::MIN_POSITIVE / 3.0,
            1e308,
        ] {
            let text = serde_json::to_string(&S(x)).unwrap();
            let back: S = serde_json::from_str(&text).unwrap();
            assert_eq!(back.0.to_bits(), x.to_bits(), "{text}");
        }
        assert!(serde_json::from_str::<S>("\"3ff000000000000\"").is_err());
        assert!(serde_json::from_str::<S>("\"3ff000000000000g\"").is_err());
        assert!(serde_json::from_str::<S>("1.0").is_err());
    }
}
