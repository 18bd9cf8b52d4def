//! Checks of what C hands in: NULL pointers, non-finite numbers, short buffers. Each check
//! runs before anything is written, so a refused call leaves the caller's buffers and the
//! handles as they were.

use crate::error::{Failure, TSR_ERR_NOT_FINITE, TSR_ERR_NULL, TSR_ERR_SIZE};

/// The most elements a caller's array may claim: keeps `len × size_of` far below
/// `isize::MAX`, which `slice::from_raw_parts` requires.
pub const MAX_ELEMENTS: usize = 1 << 32;

/// `p` as a reference, or [`TSR_ERR_NULL`] naming `what`.
///
/// # Safety
/// `p` is NULL or points to a live `T`.
pub unsafe fn handle<'a, T>(p: *const T, what: &str) -> Result<&'a T, Failure> {
    p.as_ref()
        .ok_or_else(|| Failure::new(TSR_ERR_NULL, format!("{what} is NULL")))
}

/// `p` as a mutable reference, or [`TSR_ERR_NULL`].
///
/// # Safety
/// `p` is NULL or points to a live `T` that nothing else uses during the call.
pub unsafe fn handle_mut<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, Failure> {
    p.as_mut()
        .ok_or_else(|| Failure::new(TSR_ERR_NULL, format!("{what} is NULL")))
}

/// The finite numbers `xs`, or [`TSR_ERR_NOT_FINITE`] naming the first bad element.
pub fn finite(xs: &[f64], what: &str) -> Result<(), Failure> {
    match xs.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Failure::new(
            TSR_ERR_NOT_FINITE,
            format!("{what}[{i}] is {} (must be finite)", xs[i]),
        )),
    }
}

/// The finite number `x`, or [`TSR_ERR_NOT_FINITE`] naming it.
pub fn scalar(x: f64, what: &str) -> Result<(), Failure> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(Failure::new(
            TSR_ERR_NOT_FINITE,
            format!("{what} is {x} (must be finite)"),
        ))
    }
}

/// The `N` finite doubles at `p` (a C array `double what[N]`).
///
/// # Safety
/// `p` is NULL or points to at least `N` readable doubles.
pub unsafe fn array<const N: usize>(p: *const f64, what: &str) -> Result<[f64; N], Failure> {
    let p = handle(p, what)?;
    let xs: [f64; N] = std::ptr::read_unaligned(p as *const f64 as *const [f64; N]);
    finite(&xs, what)?;
    Ok(xs)
}

/// The `n` elements at `p` as a slice; `p` may be NULL only when `n` is 0.
///
/// # Safety
/// `p` is NULL or points to at least `n` readable elements.
pub unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Failure> {
    if n == 0 {
        return Ok(&[]);
    }
    if n > MAX_ELEMENTS {
        return Err(Failure::new(
            TSR_ERR_SIZE,
            format!("{what}: a count of {n} is too large"),
        ));
    }
    let p = handle(p, what)?;
    Ok(std::slice::from_raw_parts(p, n))
}

/// The caller's buffer `p` of `len` doubles, of which `need` will be written; refused when
/// NULL or shorter.
///
/// # Safety
/// `p` is NULL or points to at least `len` writable doubles.
pub unsafe fn out<'a>(
    p: *mut f64,
    len: usize,
    need: usize,
    what: &str,
) -> Result<&'a mut [f64], Failure> {
    let p = handle_mut(p, what)?;
    if len < need {
        return Err(Failure::new(
            TSR_ERR_SIZE,
            format!("{what} holds {len} doubles, {need} are needed"),
        ));
    }
    Ok(std::slice::from_raw_parts_mut(p, need))
}
