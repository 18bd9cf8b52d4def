use super::SchemaError;
use std::path::Path;

/// Serialisation format, chosen by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileFormat {
    /// `.json`
    Json,
    /// `.ron`
    Ron,
}

impl FileFormat {
    /// The format of a path by its extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Self, SchemaError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
        {
            Some(e) if e == "json" => Ok(Self::Json),
            Some(e) if e == "ron" => Ok(Self::Ron),
            _ => Err(SchemaError::UnknownExtension),
        }
    }

    /// Parse text in this format.
    pub fn parse<T: serde::de::DeserializeOwned>(self, text: &str) -> Result<T, SchemaError> {
        match self {
            Self::Json => Ok(serde_json::from_str(text)?),
            Self::Ron => Ok(ron::from_str(text)?),
        }
    }

    /// Serialise in this format (pretty, with a trailing newline).
    pub fn render<T: serde::Serialize>(self, value: &T) -> Result<String, SchemaError> {
        let mut s = match self {
            Self::Json => serde_json::to_string_pretty(value)?,
            Self::Ron => ron::ser::to_string_pretty(value, ron::ser::PrettyConfig::default())
                .map_err(|e| SchemaError::invalid("(whole file)", e.to_string()))?,
        };
        s.push('\n');
        Ok(s)
    }
}
