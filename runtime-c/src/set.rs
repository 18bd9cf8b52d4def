//! `tsr_set`: a tube set that has passed the runtime's whole check, its data copied out into
//! caller buffers, the ancillary law, the Ξ̄ test and the prediction model f_d.

use crate::args::{array, finite, handle, out};
use crate::error::{
    guard, guard_status, write_c_string, Failure, TsrError, TSR_ERR_INPUT, TSR_ERR_IO,
    TSR_ERR_NULL, TSR_ERR_SET, TSR_ERR_SIZE,
};
use std::ffi::{c_char, CStr};
use std::path::Path;
use tubesynth_runtime::model::{Input, State};
use tubesynth_runtime::{SchemaError, TubeSet};

/// A checked tube set (C: opaque `tsr_set`).
pub struct TsrSet {
    pub(crate) set: TubeSet,
}

/// Sizes and scalars of a set (C: `tsr_set_info`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TsrSetInfo {
    /// Sample time, s.
    pub ts: f64,
    /// Nominal speed v̄, m/s.
    pub v_nominal: f64,
    /// Road friction of the set.
    pub mu: f64,
    /// Half-width of Z on s, m.
    pub s_z: f64,
    /// Half-width of Z on e_y, m.
    pub y_z: f64,
    /// Rows of Ξ̄.
    pub n_state_rows: usize,
    /// Rows of Z's H outer bound.
    pub n_z_rows: usize,
    /// Columns of W_d's generators.
    pub n_w_generators: usize,
}

fn load(path: *const c_char) -> Result<*mut TsrSet, Failure> {
    if path.is_null() {
        return Err(Failure::new(TSR_ERR_NULL, "path is NULL"));
    }
    // SAFETY: the caller passes a NUL-terminated string (header contract)
    let path = unsafe { CStr::from_ptr(path) }
        .to_str()
        .map_err(|_| Failure::new(TSR_ERR_INPUT, "path is not UTF-8"))?;
    let set = TubeSet::load(Path::new(path)).map_err(|e| {
        let code = match e {
            SchemaError::Io(_) => TSR_ERR_IO,
            _ => TSR_ERR_SET,
        };
        Failure::new(code, format!("{path}: {e}"))
    })?;
    Ok(Box::into_raw(Box::new(TsrSet { set })))
}

/// Load and check a set file; NULL when refused (the reason in `err`).
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `err` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn tsr_set_load(path: *const c_char, err: *mut TsrError) -> *mut TsrSet {
    guard(err, std::ptr::null_mut(), || load(path)).0
}

/// Free a set; NULL is a no-op.
///
/// # Safety
/// `set` is NULL or came from [`tsr_set_load`] and was not freed before.
#[no_mangle]
pub unsafe extern "C" fn tsr_set_free(set: *mut TsrSet) {
    if !set.is_null() {
        // a panic in a destructor must not unwind into C either
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| drop(Box::from_raw(set))));
    }
}

/// Copy `values` into the caller's buffer (`len` doubles).
unsafe fn copy_out(values: &[f64], p: *mut f64, len: usize, what: &str) -> Result<(), Failure> {
    out(p, len, values.len(), what)?.copy_from_slice(values);
    Ok(())
}

fn rows<const C: usize>(m: &nalgebra::SMatrix<f64, 6, C>) -> Vec<f64> {
    (0..6)
        .flat_map(|i| (0..C).map(move |j| m[(i, j)]))
        .collect()
}

/// Run `body` on the set behind `set`.
unsafe fn with_set(
    set: *const TsrSet,
    err: *mut TsrError,
    body: impl FnOnce(&TubeSet) -> Result<(), Failure>,
) -> i32 {
    guard_status(err, || body(&handle(set, "set")?.set))
}

/// Sizes and scalars.
///
/// # Safety
/// Pointers NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn tsr_set_info_get(
    set: *const TsrSet,
    out_info: *mut TsrSetInfo,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| {
        let f = s.file();
        let info = TsrSetInfo {
            ts: s.ts(),
            v_nominal: s.v_nominal(),
            mu: f.model.mu,
            s_z: s.s_z(),
            y_z: s.y_z(),
            n_state_rows: s.state_b().len(),
            n_z_rows: f.tube.h.b.len(),
            n_w_generators: f.disturbance.generators.first().map_or(0, Vec::len),
        };
        *crate::args::handle_mut(out_info, "out")? = info;
        Ok(())
    })
}

/// The vehicle name, NUL-terminated.
///
/// # Safety
/// `buf` is NULL or holds `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn tsr_set_vehicle_name(
    set: *const TsrSet,
    buf: *mut c_char,
    len: usize,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| {
        let name = &s.file().vehicle.name;
        let buf = crate::args::handle_mut(buf, "buf")?;
        if len <= name.len() {
            return Err(Failure::new(
                TSR_ERR_SIZE,
                format!("buf holds {len} bytes, {} are needed", name.len() + 1),
            ));
        }
        write_c_string(name, std::slice::from_raw_parts_mut(buf, len));
        Ok(())
    })
}

/// K (3 × 6), row-major.
///
/// # Safety
/// `out_k` is NULL or holds `len` doubles.
#[no_mangle]
pub unsafe extern "C" fn tsr_set_k(
    set: *const TsrSet,
    out_k: *mut f64,
    len: usize,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| {
        let k = s.k();
        let v: Vec<f64> = (0..3)
            .flat_map(|i| (0..6).map(move |j| k[(i, j)]))
            .collect();
        copy_out(&v, out_k, len, "out")
    })
}

/// Ad (6 × 6), row-major.
///
/// # Safety
/// `out_ad` is NULL or holds `len` doubles.
#[no_mangle]
pub unsafe extern "C" fn tsr_set_ad(
    set: *const TsrSet,
    out_ad: *mut f64,
    len: usize,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| {
        copy_out(&rows(&s.model().ad), out_ad, len, "out")
    })
}

/// Bd (6 × 3), row-major.
///
/// # Safety
/// `out_bd` is NULL or holds `len` doubles.
#[no_mangle]
pub unsafe extern "C" fn tsr_set_bd(
    set: *const TsrSet,
    out_bd: *mut f64,
    len: usize,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| {
        copy_out(&rows(&s.model().bd), out_bd, len, "out")
    })
}

/// Γ (6 × 6), row-major.
///
/// # Safety
/// `out_gamma` is NULL or holds `len` doubles.
#[no_mangle]
pub unsafe extern "C" fn tsr_set_gamma(
    set: *const TsrSet,
    out_gamma: *mut f64,
    len: usize,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| {
        copy_out(&rows(&s.model().gamma), out_gamma, len, "out")
    })
}

/// Rows a (n × 6, row-major) and b (n) into the caller's buffers, both checked first.
unsafe fn copy_rows(
    a_rows: &[Vec<f64>],
    b_rows: &[f64],
    (a, a_len): (*mut f64, usize),
    (b, b_len): (*mut f64, usize),
) -> Result<(), Failure> {
    let n = b_rows.len();
    let a_out = out(a, a_len, 6 * n, "a")?;
    let b_out = out(b, b_len, n, "b")?;
    for (dst, row) in a_out.chunks_exact_mut(6).zip(a_rows) {
        dst.copy_from_slice(row);
    }
    b_out.copy_from_slice(b_rows);
    Ok(())
}

/// Ξ̄'s rows.
///
/// # Safety
/// `a` holds `a_len` doubles, `b` `b_len` (or NULL).
#[no_mangle]
pub unsafe extern "C" fn tsr_set_state_rows(
    set: *const TsrSet,
    a: *mut f64,
    a_len: usize,
    b: *mut f64,
    b_len: usize,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| {
        let (sa, sb) = (s.state_a(), s.state_b());
        let a_rows: Vec<Vec<f64>> = (0..sa.nrows())
            .map(|i| (0..6).map(|j| sa[(i, j)]).collect())
            .collect();
        copy_rows(&a_rows, sb.as_slice(), (a, a_len), (b, b_len))
    })
}

/// Z's H outer bound.
///
/// # Safety
/// `a` holds `a_len` doubles, `b` `b_len` (or NULL).
#[no_mangle]
pub unsafe extern "C" fn tsr_set_z_rows(
    set: *const TsrSet,
    a: *mut f64,
    a_len: usize,
    b: *mut f64,
    b_len: usize,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| {
        let h = &s.file().tube.h;
        copy_rows(&h.a, &h.b, (a, a_len), (b, b_len))
    })
}

/// Two boxes of 3 into `lo` and `hi`.
unsafe fn copy_box(lo: *mut f64, hi: *mut f64, l: [f64; 3], h: [f64; 3]) -> Result<(), Failure> {
    let lo = out(lo, 3, 3, "lo")?;
    let hi = out(hi, 3, 3, "hi")?;
    lo.copy_from_slice(&l);
    hi.copy_from_slice(&h);
    Ok(())
}

/// Ū.
///
/// # Safety
/// `lo`, `hi`: NULL or 3 doubles each.
#[no_mangle]
pub unsafe extern "C" fn tsr_set_input_box(
    set: *const TsrSet,
    lo: *mut f64,
    hi: *mut f64,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| copy_box(lo, hi, s.input_lo(), s.input_hi()))
}

/// U.
///
/// # Safety
/// `lo`, `hi`: NULL or 3 doubles each.
#[no_mangle]
pub unsafe extern "C" fn tsr_set_actuator_box(
    set: *const TsrSet,
    lo: *mut f64,
    hi: *mut f64,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| {
        copy_box(lo, hi, s.actuator_lo(), s.actuator_hi())
    })
}

/// The rate bound per step.
///
/// # Safety
/// `rate`: NULL or 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn tsr_set_rate(
    set: *const TsrSet,
    rate: *mut f64,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| copy_out(&s.rate(), rate, 3, "rate"))
}

/// W_d's generators G (6 × m), row-major.
///
/// # Safety
/// `out_g` is NULL or holds `len` doubles.
#[no_mangle]
pub unsafe extern "C" fn tsr_set_w_generators(
    set: *const TsrSet,
    out_g: *mut f64,
    len: usize,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| {
        let g: Vec<f64> = s.file().disturbance.generators.concat();
        copy_out(&g, out_g, len, "out")
    })
}

/// The ancillary law, clipped to U; bit j of `*clipped_mask`: input j was clipped.
///
/// # Safety
/// Arrays of 3, 6, 6 and 3 doubles (or NULL); `clipped_mask` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn tsr_ancillary(
    set: *const TsrSet,
    u_bar: *const f64,
    xi: *const f64,
    xi_bar: *const f64,
    u: *mut f64,
    clipped_mask: *mut i32,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| {
        let (u_bar, xi, xi_bar) = (
            array::<3>(u_bar, "u_bar")?,
            array::<6>(xi, "xi")?,
            array::<6>(xi_bar, "xi_bar")?,
        );
        let u = out(u, 3, 3, "u")?;
        let a = s.ancillary(&u_bar, &xi, &xi_bar);
        u.copy_from_slice(&a.u);
        if let Some(mask) = clipped_mask.as_mut() {
            *mask = (0..3).filter(|&j| a.clipped[j]).map(|j| 1 << j).sum();
        }
        Ok(())
    })
}

/// Whether ξ is in Ξ̄ to `tol`.
///
/// # Safety
/// `xi`: NULL or 6 doubles; `inside` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn tsr_set_in_tightened_state(
    set: *const TsrSet,
    xi: *const f64,
    tol: f64,
    inside: *mut i32,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| {
        let xi = array::<6>(xi, "xi")?;
        finite(&[tol], "tol")?;
        if tol < 0.0 {
            return Err(Failure::new(
                TSR_ERR_INPUT,
                format!("tol is {tol}, must be ≥ 0"),
            ));
        }
        let inside = crate::args::handle_mut(inside, "inside")?;
        let ok = s.in_tightened_state(&xi, tol);
        *inside = i32::from(ok);
        Ok(())
    })
}

/// ξ_next = f_d(ξ, u) with road heading rate ψ̇_d.
///
/// # Safety
/// Arrays of 6, 3 and 6 doubles (or NULL).
#[no_mangle]
pub unsafe extern "C" fn tsr_set_step_model(
    set: *const TsrSet,
    xi: *const f64,
    u: *const f64,
    psi_dot_d: f64,
    xi_next: *mut f64,
    err: *mut TsrError,
) -> i32 {
    with_set(set, err, |s| {
        let (xi, u) = (array::<6>(xi, "xi")?, array::<3>(u, "u")?);
        finite(&[psi_dot_d], "psi_dot_d")?;
        let next = s.model().step(&State::from(xi), &Input::from(u), psi_dot_d);
        out(xi_next, 6, 6, "xi_next")?.copy_from_slice(next.as_slice());
        Ok(())
    })
}
