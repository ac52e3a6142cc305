//! One entry point per input format, from raw bytes, for the fuzz targets (fuzz/) and the
//! replay of their finds in `cargo test` (crates/cli/tests/bad_inputs.rs): each parses the
//! bytes the way the command that reads such a file does and returns the verdict as text.
//! A panic, a hang or an allocation beyond the documented limits is the bug a fuzzer looks
//! for; an `Err` is the contract working.

use std::path::Path;
use std::sync::{Arc, OnceLock};

/// The fuzzed formats, in the names of `fuzz/fuzz_targets/*.rs` and `tests/fuzz/*/`.
pub const TARGETS: [&str; 9] = [
    "scenario",
    "suite",
    "urdf",
    "dh",
    "estimates",
    "results",
    "tolerances",
    "png",
    "mesh",
];

/// Parses `data` as `target` (one of [`TARGETS`]): `Ok` with a summary, or the error text.
pub fn parse(target: &str, data: &[u8]) -> Result<String, String> {
    let text = || std::str::from_utf8(data).map_err(|e| format!("not UTF-8: {e}"));
    let shown = |e: &dyn std::fmt::Display| e.to_string();
    match target {
        "scenario" => scene::Scenario::check_toml(Path::new("fuzz.toml"), text()?)
            .map(|()| "scenario".into())
            .map_err(|e| shown(&e)),
        "suite" => crate::Suite::parse(text()?, Path::new("fuzz/suite.toml"))
            .map(|s| s.name)
            .map_err(|e| shown(&e)),
        "urdf" => kinematics::urdf::parse_urdf(text()?, Path::new("fuzz.urdf"), Path::new("fuzz"))
            .map(|m| m.name().to_string())
            .map_err(|e| shown(&e)),
        "dh" => kinematics::dh::parse_dh(text()?, Path::new("fuzz.dh.toml"))
            .map(|m| m.name().to_string())
            .map_err(|e| shown(&e)),
        "estimates" => {
            let model = estimates_model()?;
            crate::parse_estimates(text()?, Path::new("fuzz.json"), &model, 4)
                .map(|e| e.tracker)
                .map_err(|e| shown(&e))
        }
        "results" => eval::parse_results(text()?, Path::new("results.json"))
            .map(|r| r.suite)
            .map_err(|e| shown(&e)),
        "tolerances" => eval::Tolerances::parse(text()?, Path::new("tolerances.toml"))
            .map(|_| "tolerances".into())
            .map_err(|e| shown(&e)),
        "png" => png(data),
        "mesh" => mesh(data),
        other => Err(format!("no fuzz target `{other}`")),
    }
}

/// The shipped mouse-hand model (8 state values) the estimates target checks against.
fn estimates_model() -> Result<Arc<kinematics::Model>, String> {
    static MODEL: OnceLock<Result<Arc<kinematics::Model>, String>> = OnceLock::new();
    MODEL
        .get_or_init(|| {
            let path =
                Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/mouse_hand.dh.toml");
            kinematics::load_model(&path)
                .map(Arc::new)
                .map_err(|e| e.to_string())
        })
        .clone()
}

/// The three pixel formats datasets use, each decoded from the same bytes.
fn png(data: &[u8]) -> Result<String, String> {
    use vision::io::decode_png;
    let path = Path::new("fuzz.png");
    let results = [
        decode_png::<u16>(data, path).map(|i| i.width()),
        decode_png::<u8>(data, path).map(|i| i.width()),
        decode_png::<[u8; 3]>(data, path).map(|i| i.width()),
    ];
    let mut errors = Vec::new();
    for r in results {
        match r {
            Ok(width) => return Ok(format!("{width} px wide")),
            Err(e) => errors.push(e.to_string()),
        }
    }
    Err(errors.join("; "))
}

/// STL, OBJ or Collada by the first byte (mod 3), the mesh from the rest.
fn mesh(data: &[u8]) -> Result<String, String> {
    let Some((&kind, bytes)) = data.split_first() else {
        return Err("empty".into());
    };
    let name = ["fuzz.stl", "fuzz.obj", "fuzz.dae"][usize::from(kind % 3)];
    kinematics::mesh::mesh_from_bytes(Path::new(name), bytes, [1.0; 3])
        .map(|m| format!("{} triangles", m.triangles.len()))
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_target_answers_without_panicking() {
        for target in TARGETS {
            // an empty tolerances file is every default, as documented
            let empty_is_valid = target == "tolerances";
            assert_eq!(parse(target, b"").is_ok(), empty_is_valid, "{target}");
            assert!(parse(target, &[0xff, 0xfe, 0x00]).is_err(), "{target}");
        }
        assert!(parse("nope", b"").is_err_and(|e| e.contains("no fuzz target")));
    }

    #[test]
    fn a_valid_input_passes() {
        let tolerances = "[default]\nabsolute = 0.0\nrelative = 0.05\n";
        assert!(parse("tolerances", tolerances.as_bytes()).is_ok());
        let estimates = r#"{"format": "artrack-estimates/1", "tracker": "t", "frames": []}"#;
        assert_eq!(parse("estimates", estimates.as_bytes()), Ok("t".into()));
    }
}
