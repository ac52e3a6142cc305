//! Reading the JSON files users and other programs hand us (estimates files, results.json for
//! `compare`): a size budget checked before anything is read, and parse errors that say what
//! to write instead when the file holds a number JSON does not have (`NaN`, `Infinity`: what
//! Python's `json` module and JavaScript's `JSON.stringify` fallbacks emit).
//!
//! The token scan is our own (a dozen lines over the text) because serde_json reports such a
//! file only as "expected value at line L column C" and keeps no token.

use serde::de::DeserializeOwned;
use std::path::Path;

/// Default budget of a JSON input file (1 GiB); larger files are refused before reading.
pub const MAX_JSON_BYTES: u64 = 1 << 30;

/// Why a JSON input could not be read (the message names the place and the fix).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct InputError {
    /// The file.
    pub path: String,
    /// What is wrong and what to do.
    pub message: String,
}

impl InputError {
    fn new(path: &Path, message: String) -> Self {
        Self {
            path: path.display().to_string(),
            message,
        }
    }
}

/// Reads `path` as UTF-8 text, refusing files larger than `max_bytes` before reading them.
pub fn read_text(path: &Path, max_bytes: u64) -> Result<String, InputError> {
    let size = std::fs::metadata(path)
        .map_err(|e| InputError::new(path, e.to_string()))?
        .len();
    if size > max_bytes {
        return Err(InputError::new(
            path,
            format!(
                "{size} bytes is beyond the input budget of {max_bytes} bytes; split the file, \
                 or raise the budget (`--max-input-mb`) if it really is that large"
            ),
        ));
    }
    std::fs::read_to_string(path).map_err(|e| InputError::new(path, e.to_string()))
}

/// Parses `text` (read from `path`) as JSON into `T`, explaining non-JSON numbers.
pub fn parse_json<T: DeserializeOwned>(text: &str, path: &Path) -> Result<T, InputError> {
    serde_json::from_str(text).map_err(|e| InputError::new(path, explain(text, &e)))
}

/// Reads and parses a JSON file within the default budget.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T, InputError> {
    parse_json(&read_text(path, MAX_JSON_BYTES)?, path)
}

/// The serde_json error, or, when the text holds a bare `NaN` / `Infinity` token, what to
/// write instead.
pub fn explain(text: &str, error: &serde_json::Error) -> String {
    match non_json_number(text) {
        Some((line, column, token)) => format!(
            "line {line} column {column}: `{token}` is not JSON; write null for no estimate \
             (Python: json.dump(..., allow_nan=False) finds these)"
        ),
        None => error.to_string(),
    }
}

/// The first `NaN`, `Infinity` or `-Infinity` outside a string, as (line, column, token),
/// both 1-based.
pub fn non_json_number(text: &str) -> Option<(usize, usize, &'static str)> {
    let (mut in_string, mut escaped) = (false, false);
    let (mut line, mut line_start) = (1, 0);
    for (i, c) in text.char_indices() {
        if in_string {
            (in_string, escaped) = match (escaped, c) {
                (true, _) => (true, false),
                (false, '\\') => (true, true),
                (false, '"') => (false, false),
                _ => (true, false),
            };
            continue;
        }
        match c {
            '"' => in_string = true,
            '\n' => (line, line_start) = (line + 1, i + 1),
            _ => {
                let rest = &text[i..];
                let column = text[line_start..i].chars().count() + 1;
                for token in ["-Infinity", "Infinity", "NaN"] {
                    if rest.starts_with(token) {
                        return Some((line, column, token));
                    }
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bare_non_numbers_are_found_with_their_place() {
        assert_eq!(non_json_number("{\"a\": NaN}"), Some((1, 7, "NaN")));
        assert_eq!(
            non_json_number("[1,\n  -Infinity]"),
            Some((2, 3, "-Infinity"))
        );
        assert_eq!(non_json_number("[Infinity]"), Some((1, 2, "Infinity")));
    }

    #[test]
    fn tokens_inside_strings_are_text() {
        assert_eq!(non_json_number(r#"{"tracker": "NaN \" Infinity"}"#), None);
        assert_eq!(
            non_json_number(r#"{"a": "\\", "b": NaN}"#),
            Some((1, 18, "NaN"))
        );
    }

    #[test]
    fn the_message_says_what_to_write() {
        let text = "{\"confidence\": NaN}";
        let Err(error) = serde_json::from_str::<serde_json::Value>(text) else {
            panic!("NaN parsed as JSON")
        };
        let message = explain(text, &error);
        assert!(
            message.contains("line 1 column 16: `NaN` is not JSON; write null"),
            "{message}"
        );
    }

    #[test]
    fn files_beyond_the_budget_are_refused_before_reading() {
        let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
        let path = dir.path().join("big.json");
        std::fs::write(&path, "[1, 2, 3]").unwrap_or_else(|e| panic!("{e}"));
        let message = read_text(&path, 4)
            .err()
            .map(|e| e.message)
            .unwrap_or_default();
        assert!(
            message.contains("9 bytes is beyond the input budget of 4 bytes"),
            "{message}"
        );
        assert_eq!(read_text(&path, 9).ok().as_deref(), Some("[1, 2, 3]"));
    }
}
