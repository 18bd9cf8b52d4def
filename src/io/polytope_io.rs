//! Conversion between polytope files and [`Polytope`] / [`Zonotope`].
//!
//! Reading: a `z` entry gives a zonotope (its exact polytope is built on demand); otherwise
//! `v` gives the hull of the points and `h` the H-set. When a file has both `h` and `v` they
//! must describe the same set (checked with [`crate::polytope::tolerance::SET_TOL`]).
//! Writing fills **both** representations in minimal form (and `z` for zonotopes).

use crate::polytope::{HRep, Polytope, PolytopeError, Zonotope, ZonotopeLimits};
use nalgebra::{DMatrix, DVector};
use std::path::Path;
use tubesynth_runtime::schema::{
    FileFormat, HFile, PolytopeFile, SchemaError, SchemaFile, ZFile, POLYTOPE_FORMAT,
    POLYTOPE_VERSION,
};

/// A set read from a file.
#[derive(Debug, Clone)]
pub enum SetFile {
    /// A polytope (from `h` and/or `v`).
    Polytope(Polytope),
    /// A zonotope (from `z`).
    Zonotope(Zonotope),
}

impl SetFile {
    /// Ambient dimension.
    pub fn dim(&self) -> usize {
        match self {
            SetFile::Polytope(p) => p.dim(),
            SetFile::Zonotope(z) => z.dim(),
        }
    }

    /// The set as a polytope (exact conversion for zonotopes, within `limits`).
    pub fn to_polytope(&self, limits: &ZonotopeLimits) -> Result<Polytope, PolytopeError> {
        match self {
            SetFile::Polytope(p) => Ok(p.clone()),
            SetFile::Zonotope(z) => z.to_polytope(limits),
        }
    }
}

/// Errors of reading a set file: the schema's or the set's.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file is not a valid polytope file.
    #[error(transparent)]
    Schema(#[from] SchemaError),
    /// The file is valid but describes no admissible set.
    #[error(transparent)]
    Set(#[from] PolytopeError),
}

fn rows_to_matrix(rows: &[Vec<f64>], ncols: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), ncols, |i, j| rows[i][j])
}

/// Read a polytope file (`.json` or `.ron`).
pub fn read_set(path: &Path) -> Result<SetFile, ReadError> {
    let f = PolytopeFile::load(path)?;
    file_to_set(&f)
}

/// Interpret a validated [`PolytopeFile`].
pub fn file_to_set(f: &PolytopeFile) -> Result<SetFile, ReadError> {
    let n = f.dim;
    if let Some(z) = &f.z {
        let m = z.generators[0].len();
        let g = rows_to_matrix(&z.generators, m);
        return Ok(SetFile::Zonotope(Zonotope::new(
            DVector::from_column_slice(&z.center),
            g,
        )?));
    }
    let from_h = f.h.as_ref().map(|h| -> Result<Polytope, PolytopeError> {
        let hr = HRep::with_equalities(
            rows_to_matrix(&h.a, n),
            DVector::from_column_slice(&h.b),
            rows_to_matrix(&h.ae, n),
            DVector::from_column_slice(&h.be),
        )?;
        Ok(Polytope::from_hrep(hr))
    });
    match (&f.v, from_h) {
        (Some(v), h) => {
            let p = Polytope::from_rows(n, v)?;
            if let Some(h) = h {
                let h = h?;
                if !p.approx_eq(&h)? {
                    return Err(SchemaError::Invalid {
                        field: "h/v".into(),
                        problem: "the H- and V-representations describe different sets".into(),
                    }
                    .into());
                }
            }
            Ok(SetFile::Polytope(p))
        }
        (None, Some(h)) => Ok(SetFile::Polytope(h?)),
        (None, None) => unreachable!("validated: some representation is present"),
    }
}

fn matrix_to_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// The file contents for a polytope (and optionally the zonotope it came from).
pub fn set_to_file(p: &Polytope, z: Option<&Zonotope>) -> Result<PolytopeFile, PolytopeError> {
    let c = p.canonical()?;
    let h = HFile {
        a: matrix_to_rows(&c.h.a),
        b: c.h.b.iter().copied().collect(),
        ae: matrix_to_rows(&c.h.ae),
        be: c.h.be.iter().copied().collect(),
    };
    let v = c
        .vertices
        .column_iter()
        .map(|col| col.iter().copied().collect())
        .collect();
    let z = z.map(|z| ZFile {
        center: z.center().iter().copied().collect(),
        generators: matrix_to_rows(z.generators()),
    });
    Ok(PolytopeFile {
        format: POLYTOPE_FORMAT.into(),
        version: POLYTOPE_VERSION,
        dim: p.dim(),
        h: Some(h),
        v: Some(v),
        z,
    })
}

/// Errors of writing a set file.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The output path's extension is not `.json` or `.ron`, or serialisation failed.
    #[error(transparent)]
    Schema(#[from] SchemaError),
    /// The set could not be converted.
    #[error(transparent)]
    Set(#[from] PolytopeError),
    /// The file system refused.
    #[error("cannot write: {0}")]
    Io(#[from] std::io::Error),
}

/// Convert and write atomically.
pub fn write_set(path: &Path, p: &Polytope, z: Option<&Zonotope>) -> Result<(), WriteError> {
    let fmt = FileFormat::from_path(path)?;
    let file = set_to_file(p, z)?;
    super::write_atomic_with(path, |w| fmt.write_to(&file, w))?;
    Ok(())
}

pub use ReadError as SetReadError;
pub use WriteError as SetWriteError;
