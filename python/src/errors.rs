//! The exception hierarchy: `tubesynth.Error` and one subclass per module. Every message is
//! the one line the CLI prints for the same failure (`PATH: what failed`).

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::PyErr;

create_exception!(
    tubesynth,
    Error,
    PyException,
    "Base of every tubesynth error; the message is the one line the CLI prints."
);
create_exception!(
    tubesynth,
    SchemaError,
    Error,
    "A set, vehicle or polytope file that cannot be read as its schema."
);
create_exception!(
    tubesynth,
    CertificateError,
    SchemaError,
    "A well-formed set file whose certificate or tightened sets fail the check."
);
create_exception!(
    tubesynth,
    SynthesisError,
    Error,
    "A vehicle for which no certified tube could be synthesised."
);
create_exception!(
    tubesynth,
    TuneError,
    Error,
    "Bad tuning settings, or a vehicle the tuner cannot search."
);
create_exception!(
    tubesynth,
    MpcError,
    Error,
    "Bad MPC settings or step input (a failed QP is a plan status, not an error)."
);
create_exception!(
    tubesynth,
    MonitorError,
    Error,
    "Bad monitor settings or observation (a void guarantee is a status, not an error)."
);
create_exception!(
    tubesynth,
    PolytopeError,
    Error,
    "Bad polytope data, or an operation the polytope algebra refuses."
);
create_exception!(
    tubesynth,
    CampaignError,
    Error,
    "A scenario that cannot be simulated, or campaign parts that cannot be merged."
);
create_exception!(
    tubesynth,
    InputError,
    Error,
    "A wrong-sized or non-finite argument."
);

/// `InputError` with `message`.
pub fn input(message: impl Into<String>) -> PyErr {
    InputError::new_err(message.into())
}

/// A vector of exactly `N` finite numbers, or the error `make(message)`.
pub fn fixed<const N: usize>(
    v: &[f64],
    what: &str,
    make: fn(String) -> PyErr,
) -> Result<[f64; N], PyErr> {
    let arr: [f64; N] = v
        .try_into()
        .map_err(|_| make(format!("{what} must have {N} entries, has {}", v.len())))?;
    if let Some(i) = arr.iter().position(|x| !x.is_finite()) {
        return Err(make(format!("{what}[{i}] is {} (must be finite)", arr[i])));
    }
    Ok(arr)
}
