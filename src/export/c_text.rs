//! C source text for the exported header: numbers that read back bit for bit, and
//! `static const double` arrays with a comment naming their meaning.
//!
//! Every number is Rust's shortest round-trip form (`{:?}`: the fewest digits that parse back
//! to the same double), which a C compiler's correctly rounded decimal conversion reads back
//! exactly; it always carries a `.` or an exponent, so C reads it as a double.

use std::fmt::Write;

/// `x` as a C double literal that reads back as the same double.
pub(super) fn num(x: f64) -> String {
    format!("{x:?}")
}

/// `static const double {decl} = {…};` of `xs`, under the comment `comment`.
pub(super) fn array_1d(out: &mut String, comment: &str, decl: &str, xs: &[f64]) {
    let body: Vec<String> = xs.iter().map(|&x| num(x)).collect();
    let _ = writeln!(out, "/* {comment} */");
    let _ = writeln!(out, "static const double {decl} = {{{}}};", body.join(", "));
}

/// `static const double {decl} = {{…}, …};` of `rows`, one row a line, under `comment`.
pub(super) fn array_2d(out: &mut String, comment: &str, decl: &str, rows: &[Vec<f64>]) {
    let _ = writeln!(out, "/* {comment} */");
    let _ = writeln!(out, "static const double {decl} = {{");
    for r in rows {
        let body: Vec<String> = r.iter().map(|&x| num(x)).collect();
        let _ = writeln!(out, "    {{{}}},", body.join(", "));
    }
    let _ = writeln!(out, "}};");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_as_the_same_double() {
        for x in [
            0.1,
            -1.8832815981922917,
            1e-300,
            5e-324,
            1.0,
            -0.0,
            123456789.0,
        ] {
            let s = num(x);
            assert!(s.contains('.') || s.contains('e'), "{s}");
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
    }
}
