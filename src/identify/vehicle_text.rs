//! The identified vehicle file: the original text with only the value of `disturbance`
//! replaced, so that comments, layout and every other field stay as the user wrote them. The
//! result is parsed back and must equal the expected record; if the text cannot be edited that
//! way (an unusual layout), the whole record is written instead, with a comment saying so.

use crate::vehicle::{Disturbance, VehicleFile};

/// The RON text of a disturbance value (full precision: it reads back to the same numbers).
pub fn disturbance_ron(d: &Disturbance) -> String {
    let list = |v: &[f64]| {
        let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
        format!("[{}]", items.join(", "))
    };
    match d {
        Disturbance::PerStep(w) => format!("PerStep({})", list(w)),
        Disturbance::Rate(w) => format!("Rate({})", list(w)),
        Disturbance::Zonotope { generators } => {
            let rows: Vec<String> = generators
                .iter()
                .map(|g| format!("        {},", list(g)))
                .collect();
            format!("Zonotope(generators: [\n{}\n    ])", rows.join("\n"))
        }
    }
}

/// The byte range of the value of the top-level key `disturbance` in RON `text` (outside
/// comments and strings), if there is exactly one.
fn value_range(text: &str) -> Option<(usize, usize)> {
    let b = text.as_bytes();
    let (mut depth, mut i, mut found) = (0i32, 0usize, None);
    while i < b.len() {
        match b[i] {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                    i += 1;
                }
                i += 2;
                continue;
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
            }
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => depth -= 1,
            b'd' if depth == 1
                && text[i..].starts_with("disturbance")
                && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_')) =>
            {
                let mut j = i + "disturbance".len();
                while j < b.len() && b[j].is_ascii_whitespace() {
                    j += 1;
                }
                if b.get(j) == Some(&b':') {
                    if found.is_some() {
                        return None;
                    }
                    found = Some(j + 1);
                }
            }
            _ => {}
        }
        i += 1;
    }
    let start = found?;
    // the value runs to the first `,` or `)` at its own depth
    let (mut d, mut j) = (0i32, start);
    while j < b.len() {
        match b[j] {
            b'(' | b'[' | b'{' => d += 1,
            b')' | b']' | b'}' if d == 0 => break,
            b')' | b']' | b'}' => d -= 1,
            b',' if d == 0 => break,
            _ => {}
        }
        j += 1;
    }
    let value = &text[start..j];
    let lead = value.len() - value.trim_start().len();
    let trail = value.len() - value.trim_end().len();
    (j - trail > start + lead).then_some((start + lead, j - trail))
}

/// `original` (the text `old` was parsed from) with the disturbance of `new`; `new` must differ
/// from `old` in the disturbance only.
pub fn identified_text(original: &str, new: &VehicleFile) -> String {
    if let Some((a, b)) = value_range(original) {
        let text = format!(
            "{}{}{}",
            &original[..a],
            disturbance_ron(&new.disturbance),
            &original[b..]
        );
        if VehicleFile::parse(&text).is_ok_and(|f| &f == new) {
            return text;
        }
    }
    let body =
        ron::ser::to_string_pretty(new, ron::ser::PrettyConfig::default()).unwrap_or_default();
    format!("// written by `tubesynth identify` (the original layout could not be kept)\n{body}\n")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::DEFAULT_VEHICLE;

    #[test]
    fn only_the_disturbance_changes_and_it_reads_back() {
        let old = VehicleFile::parse(DEFAULT_VEHICLE).unwrap();
        for d in [
            Disturbance::PerStep(vec![0.1, 0.2, 0.3, 1e-3, 0.05, 1.0 / 3.0]),
            Disturbance::Zonotope {
                generators: vec![vec![0.1, 0.0, 0.2, 0.0, 0.0, 0.0]; 2],
            },
        ] {
            let mut new = old.clone();
            new.disturbance = d;
            let text = identified_text(DEFAULT_VEHICLE, &new);
            assert_eq!(VehicleFile::parse(&text).unwrap(), new);
            // the comments survive
            assert!(text.starts_with("// The paper's simulation car"), "{text}");
            assert!(!text.contains("written by"));
        }
    }
}
