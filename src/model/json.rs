//! JSON parsing for every input file: one-line errors that name the source,
//! the field path (`obstacles[3].half_extents`) and the reason.

use crate::error::{Error, Result};

/// Parse `text` as `T`.
///
/// # Errors
/// `Input`: `"{source}: {path}: {reason}"` (the path is omitted at the top level).
pub fn parse_json<T: serde::de::DeserializeOwned>(text: &str, source: &str) -> Result<T> {
    if text.trim().is_empty() {
        return Err(Error::input(format!("{source}: empty file (expected JSON)")));
    }
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let reason = e.inner().to_string();
        let reason = reason.lines().next().unwrap_or("invalid JSON");
        // Syntax errors have no meaningful path (serde reports `?`).
        if path.is_empty() || path == "." || path == "?" || e.inner().is_syntax() || e.inner().is_eof() {
            Error::input(format!("{source}: {reason}"))
        } else {
            Error::input(format!("{source}: {path}: {reason}"))
        }
    })
}
