//! `f32` parameters as the decimal a user wrote (`0.05`, not `0.05000000074505806`) in JSON
//! documents that hold numbers as `f64` (`serde_json::Value`, results.json, reports): use with
//! `#[serde(with = "vision::serde_f32")]`. The value read back is the same `f32`.

use serde::{Deserialize, Deserializer, Serializer};

/// Writes `value` as the `f64` whose shortest decimal is `value`'s shortest decimal.
pub fn serialize<S: Serializer>(value: &f32, serializer: S) -> Result<S::Ok, S::Error> {
    let decimal = value
        .to_string()
        .parse::<f64>()
        .unwrap_or(f64::from(*value));
    serializer.serialize_f64(decimal)
}

/// Reads an `f32` (any JSON or TOML number).
pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f32, D::Error> {
    f32::deserialize(deserializer)
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
    struct P {
        #[serde(with = "super")]
        x: f32,
    }

    #[test]
    fn short_decimals_and_exact_round_trips() {
        for (x, text) in [
            (0.05f32, "0.05"),
            (1.4, "1.4"),
            (0.02, "0.02"),
            (123.456, "123.456"),
        ] {
            let value = serde_json::to_value(P { x }).unwrap_or_default();
            assert_eq!(value["x"].to_string(), text);
        }
        for x in [0.05f32, 1e-7, 3.0e38, -0.0, f32::MIN_POSITIVE, 16_777_217.0] {
            let value = serde_json::to_value(P { x }).unwrap_or_default();
            let back: Result<P, _> = serde_json::from_value(value);
            assert_eq!(back.ok().map(|p| p.x.to_bits()), Some(x.to_bits()), "{x}");
        }
    }
}
