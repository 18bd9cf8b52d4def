//! Status codes, the caller's error record, and the guard every entry point runs in.
//!
//! An entry point's body returns `Result<T, Failure>`; [`guard`] runs it under
//! `catch_unwind`, so that a defect inside the runtime becomes [`TSR_ERR_INTERNAL`] with a
//! message rather than an unwind into C (undefined behaviour), and writes the outcome into the
//! caller's `tsr_error` when there is one.

use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Success.
pub const TSR_OK: i32 = 0;
/// A required pointer is NULL.
pub const TSR_ERR_NULL: i32 = 1;
/// NaN or infinity in an input.
pub const TSR_ERR_NOT_FINITE: i32 = 2;
/// A buffer is shorter than needed, or a count is too large.
pub const TSR_ERR_SIZE: i32 = 3;
/// The file cannot be read.
pub const TSR_ERR_IO: i32 = 4;
/// The set file is refused: malformed, or its check failed.
pub const TSR_ERR_SET: i32 = 5;
/// Invalid MPC settings.
pub const TSR_ERR_SETTINGS: i32 = 6;
/// An invalid argument.
pub const TSR_ERR_INPUT: i32 = 7;
/// A defect inside the runtime, caught at the boundary.
pub const TSR_ERR_INTERNAL: i32 = 8;

/// Bytes of `tsr_error::message`, the terminating NUL included.
pub const TSR_ERROR_MESSAGE_LEN: usize = 512;

/// The caller's error record (C: `tsr_error`).
#[repr(C)]
pub struct TsrError {
    /// A `TSR_*` status.
    pub code: i32,
    /// NUL-terminated UTF-8; empty on success.
    pub message: [c_char; TSR_ERROR_MESSAGE_LEN],
}

/// Why an entry point refused: a status code and a one-line message.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// A `TSR_ERR_*` code.
    pub code: i32,
    /// The message, without a trailing newline.
    pub message: String,
}

impl Failure {
    /// A failure with `code`.
    pub fn new(code: i32, message: impl Into<String>) -> Self {
        Self {
            code,
            message: message.into(),
        }
    }
}

/// Every status code with its name, NUL-terminated for C.
const STATUS_NAMES: [(i32, &str); 9] = [
    (TSR_OK, "TSR_OK\0"),
    (TSR_ERR_NULL, "TSR_ERR_NULL\0"),
    (TSR_ERR_NOT_FINITE, "TSR_ERR_NOT_FINITE\0"),
    (TSR_ERR_SIZE, "TSR_ERR_SIZE\0"),
    (TSR_ERR_IO, "TSR_ERR_IO\0"),
    (TSR_ERR_SET, "TSR_ERR_SET\0"),
    (TSR_ERR_SETTINGS, "TSR_ERR_SETTINGS\0"),
    (TSR_ERR_INPUT, "TSR_ERR_INPUT\0"),
    (TSR_ERR_INTERNAL, "TSR_ERR_INTERNAL\0"),
];

/// The name of a status code, with its terminating NUL.
pub fn status_name_c(code: i32) -> &'static str {
    STATUS_NAMES
        .iter()
        .find(|(c, _)| *c == code)
        .map_or("unknown status\0", |(_, name)| name)
}

/// The name of a status code.
pub fn status_name(code: i32) -> &'static str {
    status_name_c(code).trim_end_matches('\0')
}

/// `text` into `buf` as a NUL-terminated C string, cut at a UTF-8 character boundary when it
/// does not fit (a cut inside a character would leave invalid UTF-8 for the caller).
pub fn write_c_string(text: &str, buf: &mut [c_char]) {
    let Some(room) = buf.len().checked_sub(1) else {
        return;
    };
    let mut end = text.len().min(room);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    for (dst, &b) in buf.iter_mut().zip(&text.as_bytes()[..end]) {
        *dst = b as c_char;
    }
    buf[end] = 0;
}

/// Record `code` and `message` in `err` when it is not NULL.
///
/// # Safety
/// `err` is NULL or points to a writable `tsr_error`.
unsafe fn report(err: *mut TsrError, code: i32, message: &str) {
    if let Some(e) = err.as_mut() {
        e.code = code;
        write_c_string(message, &mut e.message);
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into());
    format!("internal error in tubesynth-runtime (please report): {what}")
}

/// Run `body`, record its outcome in `err`, and return the value or `on_failure` with the
/// code. A panic in `body` is caught and reported as [`TSR_ERR_INTERNAL`].
///
/// # Safety
/// `err` is NULL or points to a writable `tsr_error`.
pub unsafe fn guard<T>(
    err: *mut TsrError,
    on_failure: T,
    body: impl FnOnce() -> Result<T, Failure>,
) -> (T, i32) {
    let outcome = catch_unwind(AssertUnwindSafe(body))
        .unwrap_or_else(|p| Err(Failure::new(TSR_ERR_INTERNAL, panic_message(&*p))));
    match outcome {
        Ok(v) => {
            report(err, TSR_OK, "");
            (v, TSR_OK)
        }
        Err(f) => {
            report(err, f.code, &f.message);
            (on_failure, f.code)
        }
    }
}

/// [`guard`] for an entry point that returns only a status.
///
/// # Safety
/// As for [`guard`].
pub unsafe fn guard_status(err: *mut TsrError, body: impl FnOnce() -> Result<(), Failure>) -> i32 {
    guard(err, (), body).1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_message_is_cut_at_a_character_boundary_and_terminated() {
        let text = "abcξdef"; // ξ is the two bytes 3..5
        let written = |n: usize| {
            let mut buf = vec![1 as c_char; n];
            write_c_string(text, &mut buf);
            let bytes: Vec<u8> = buf.iter().map(|&c| c as u8).collect();
            let end = bytes.iter().position(|&b| b == 0).expect("terminated");
            String::from_utf8(bytes[..end].to_vec()).expect("valid UTF-8")
        };
        assert_eq!(written(5), "abc", "a cut inside ξ backs off to its start");
        assert_eq!(written(6), "abcξ");
        assert_eq!(written(64), text);
        assert_eq!(written(1), "");
        write_c_string(text, &mut []); // no room at all: nothing written, no panic
    }

    #[test]
    fn a_panic_becomes_an_internal_error() {
        let mut e = TsrError {
            code: -1,
            message: [0; TSR_ERROR_MESSAGE_LEN],
        };
        let prev = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let (v, code) = unsafe { guard(&mut e, 7, || -> Result<i32, Failure> { panic!("boom") }) };
        std::panic::set_hook(prev);
        assert_eq!((v, code, e.code), (7, TSR_ERR_INTERNAL, TSR_ERR_INTERNAL));
        let msg: Vec<u8> = e
            .message
            .iter()
            .take_while(|&&c| c != 0)
            .map(|&c| c as u8)
            .collect();
        assert!(String::from_utf8(msg).unwrap().contains("boom"));
    }
}
