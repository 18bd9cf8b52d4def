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

    /// Serialise in this format to `w`: the bytes of [`FileFormat::render`], streamed for
    /// JSON (a set of 10⁵ vertices is tens of megabytes of text), whole for RON.
    pub fn write_to<T: serde::Serialize>(
        self,
        value: &T,
        mut w: impl std::io::Write,
    ) -> std::io::Result<()> {
        match self {
            Self::Json => {
                serde_json::to_writer_pretty(&mut w, value)?;
                w.write_all(b"\n")
            }
            Self::Ron => {
                let text = self.render(value).map_err(std::io::Error::other)?;
                w.write_all(text.as_bytes())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_to_gives_the_bytes_of_render() {
        let value: std::collections::BTreeMap<&str, Vec<f64>> = [
            ("a", vec![0.1, -2.5e-300, 1e300, 3.0]),
            ("b", vec![]),
            ("c", vec![f64::MIN_POSITIVE]),
        ]
        .into_iter()
        .collect();
        for fmt in [FileFormat::Json, FileFormat::Ron] {
            let mut out = Vec::new();
            fmt.write_to(&value, &mut out).expect("written");
            let text = fmt.render(&value).expect("rendered");
            assert_eq!(String::from_utf8(out).expect("UTF-8"), text, "{fmt:?}");
        }
    }
}
