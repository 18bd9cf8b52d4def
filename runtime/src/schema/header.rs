//! What every schema file shares: reading by extension, parsing, validating, and the
//! `format`/`version` header check.

use super::{FileFormat, SchemaError};
use serde::de::DeserializeOwned;
use std::path::Path;

/// A file type with a validation step; loading and parsing always validate.
pub trait SchemaFile: DeserializeOwned {
    /// Check everything serde cannot: header, shapes, ranges.
    fn validate(&self) -> Result<(), SchemaError>;

    /// Read and validate a file; the format is chosen by extension.
    fn load(path: &Path) -> Result<Self, SchemaError> {
        let fmt = FileFormat::from_path(path)?;
        let text = std::fs::read_to_string(path)?;
        Self::parse(&text, fmt)
    }

    /// Parse and validate text.
    fn parse(text: &str, fmt: FileFormat) -> Result<Self, SchemaError> {
        let f: Self = fmt.parse(text)?;
        f.validate()?;
        Ok(f)
    }
}

/// The `format` and `version` fields must be the expected ones.
pub fn check_header(
    format: &str,
    version: u32,
    expected_format: &str,
    expected_version: u32,
) -> Result<(), SchemaError> {
    if format != expected_format {
        return Err(SchemaError::invalid(
            "format",
            format!("is {format:?}, expected {expected_format:?}"),
        ));
    }
    if version != expected_version {
        return Err(SchemaError::invalid(
            "version",
            format!("is {version}, this build reads version {expected_version}"),
        ));
    }
    Ok(())
}
