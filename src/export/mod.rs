//! Set files for other controllers ([EXPORT]): a self-contained C99 header with the certified
//! data, the ancillary law and the gauge of a disturbance in W_d, for ECUs that cannot parse
//! JSON at start-up (docs/export.md).
//!
//! Only a verified set is exported: the header carries the SHA-256 of the file it came from,
//! so a controller can tell which certified file its constants are.

mod c_header;
mod c_text;
mod w_gauge;

pub use c_header::{c_header, c_identifier};
pub use w_gauge::{gauge_basis, GaugeBasis};
