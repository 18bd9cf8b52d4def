//! The polytope file: `{"format": "tubesynth-polytope", "version": 1, "dim": n, "h": …, "v": …}`.
//!
//! * `h`: `{"a": [[…]], "b": […], "ae": [[…]], "be": […]}` meaning A x ≤ b, Aₑ x = bₑ; the
//!   equality part is optional on input (flat sets use it) and always written on output.
//! * `v`: a list of points, each with `dim` coordinates.
//! * `z`: a zonotope `{"center": […], "generators": [[…]]}`, generators as rows = dim rows,
//!   one column per generator.
//!
//! At least one of them must be present. Validation checks the header, every row's length
//! and every number's finiteness, and names the first offending field.

use super::header::{check_header, SchemaFile};
use super::SchemaError;
use serde::{Deserialize, Serialize};

/// Value of the `format` field.
pub const POLYTOPE_FORMAT: &str = "tubesynth-polytope";
/// Current `version`.
pub const POLYTOPE_VERSION: u32 = 1;

/// H-part of a polytope file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HFile {
    /// Inequality rows.
    pub a: Vec<Vec<f64>>,
    /// Inequality right-hand sides.
    pub b: Vec<f64>,
    /// Equality rows (optional on input).
    #[serde(default)]
    pub ae: Vec<Vec<f64>>,
    /// Equality right-hand sides (optional on input).
    #[serde(default)]
    pub be: Vec<f64>,
}

/// Zonotope part of a polytope file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZFile {
    /// Centre (dim entries).
    pub center: Vec<f64>,
    /// Generator matrix as `dim` rows with one column per generator.
    pub generators: Vec<Vec<f64>>,
}

/// A polytope file as read from disk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolytopeFile {
    /// Must be `"tubesynth-polytope"`.
    pub format: String,
    /// Must be 1.
    pub version: u32,
    /// Ambient dimension.
    pub dim: usize,
    /// H-representation.
    #[serde(default)]
    pub h: Option<HFile>,
    /// V-representation.
    #[serde(default)]
    pub v: Option<Vec<Vec<f64>>>,
    /// Zonotope representation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<ZFile>,
}

fn check_rows(field: &str, rows: &[Vec<f64>], len: usize) -> Result<(), SchemaError> {
    for (i, r) in rows.iter().enumerate() {
        if r.len() != len {
            return Err(SchemaError::invalid(
                format!("{field}[{i}]"),
                format!("has {} entries, expected {len}", r.len()),
            ));
        }
        check_finite(&format!("{field}[{i}]"), r)?;
    }
    Ok(())
}

fn check_finite(field: &str, xs: &[f64]) -> Result<(), SchemaError> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(j) => Err(SchemaError::invalid(
            format!("{field}[{j}]"),
            format!("is {}, not a finite number", xs[j]),
        )),
        None => Ok(()),
    }
}

impl SchemaFile for PolytopeFile {
    /// Check header, shapes and finiteness.
    fn validate(&self) -> Result<(), SchemaError> {
        check_header(
            &self.format,
            self.version,
            POLYTOPE_FORMAT,
            POLYTOPE_VERSION,
        )?;
        let n = self.dim;
        if n == 0 {
            return Err(SchemaError::invalid("dim", "must be at least 1"));
        }
        if self.h.is_none() && self.v.is_none() && self.z.is_none() {
            return Err(SchemaError::invalid(
                "h/v/z",
                "none of the representations is present",
            ));
        }
        if let Some(h) = &self.h {
            check_rows("h.a", &h.a, n)?;
            if h.b.len() != h.a.len() {
                return Err(SchemaError::invalid(
                    "h.b",
                    format!("has {} entries for {} rows of h.a", h.b.len(), h.a.len()),
                ));
            }
            check_finite("h.b", &h.b)?;
            check_rows("h.ae", &h.ae, n)?;
            if h.be.len() != h.ae.len() {
                return Err(SchemaError::invalid(
                    "h.be",
                    format!("has {} entries for {} rows of h.ae", h.be.len(), h.ae.len()),
                ));
            }
            check_finite("h.be", &h.be)?;
        }
        if let Some(v) = &self.v {
            check_rows("v", v, n)?;
        }
        if let Some(z) = &self.z {
            if z.center.len() != n {
                return Err(SchemaError::invalid(
                    "z.center",
                    format!("has {} entries, expected {n}", z.center.len()),
                ));
            }
            check_finite("z.center", &z.center)?;
            if z.generators.len() != n {
                return Err(SchemaError::invalid(
                    "z.generators",
                    format!("has {} rows, expected dim = {n}", z.generators.len()),
                ));
            }
            let m = z.generators[0].len();
            check_rows("z.generators", &z.generators, m)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FileFormat;

    #[test]
    fn header_shapes_and_numbers_are_checked() {
        let ok = r#"{"format":"tubesynth-polytope","version":1,"dim":2,"h":null,"v":[[0,0],[1,0],[0,1]]}"#;
        assert!(PolytopeFile::parse(ok, FileFormat::Json).is_ok());
        let bad_version = ok.replace("\"version\":1", "\"version\":7");
        let e = PolytopeFile::parse(&bad_version, FileFormat::Json).unwrap_err();
        assert!(e.to_string().starts_with("version:"), "{e}");
        let ragged = ok.replace("[1,0]", "[1,0,3]");
        let e = PolytopeFile::parse(&ragged, FileFormat::Json).unwrap_err();
        assert_eq!(e.to_string(), "v[1]: has 3 entries, expected 2");
        let ron_nan = "(format: \"tubesynth-polytope\", version: 1, dim: 1, v: Some([[NaN]]))";
        let e = PolytopeFile::parse(ron_nan, FileFormat::Ron).unwrap_err();
        assert!(e.to_string().contains("v[0][0]"), "{e}");
        let unknown = ok.replace("\"h\":null", "\"hh\":null");
        assert!(matches!(
            PolytopeFile::parse(&unknown, FileFormat::Json),
            Err(SchemaError::Json(_))
        ));
    }
}
