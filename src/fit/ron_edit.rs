//! Editing a RON subject file as text: replace the value at a path of field names (e.g.
//! `generators.model_b.hip`) and keep every comment and all other formatting as it was.

/// Byte index past a comment or string starting at `i`, or `None` if none starts there.
fn skip_special(b: &[u8], i: usize) -> Option<usize> {
    match (b[i], b.get(i + 1)) {
        (b'/', Some(b'/')) => Some(
            b[i..]
                .iter()
                .position(|&c| c == b'\n')
                .map_or(b.len(), |k| i + k + 1),
        ),
        (b'/', Some(b'*')) => Some(
            b[i + 2..]
                .windows(2)
                .position(|w| w == b"*/")
                .map_or(b.len(), |k| i + 2 + k + 2),
        ),
        (b'"', _) => {
            let mut k = i + 1;
            while k < b.len() && b[k] != b'"' {
                k += if b[k] == b'\\' { 2 } else { 1 };
            }
            Some((k + 1).min(b.len()))
        }
        _ => None,
    }
}

/// Index past whitespace and comments from `i`.
fn skip_blank(b: &[u8], mut i: usize) -> usize {
    while i < b.len() {
        if b[i].is_ascii_whitespace() {
            i += 1;
        } else if b[i] == b'/' && matches!(b.get(i + 1), Some(b'/' | b'*')) {
            i = skip_special(b, i).unwrap_or(i + 1);
        } else {
            break;
        }
    }
    i
}

/// The end (exclusive) of the value starting at `i`: a bracketed group, or a bare token up to
/// the next `,` or closing bracket at depth 0.
fn value_end(b: &[u8], i: usize) -> usize {
    let mut depth = 0i32;
    let mut k = i;
    while k < b.len() {
        if let Some(next) = skip_special(b, k) {
            if depth == 0 && b[k] != b'"' {
                return k;
            }
            k = next;
            continue;
        }
        match b[k] {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => {
                if depth == 0 {
                    return k;
                }
                depth -= 1;
                if depth == 0 {
                    return k + 1;
                }
            }
            b',' if depth == 0 => return k,
            _ => {}
        }
        k += 1;
    }
    k
}

/// Finds `key: value` among the entries of the group whose content starts at `start` (just
/// after its opening bracket); returns the value's span.
fn find_field(b: &[u8], start: usize, key: &str) -> Option<(usize, usize)> {
    let mut i = start;
    loop {
        i = skip_blank(b, i);
        if i >= b.len() || matches!(b[i], b')' | b']' | b'}') {
            return None;
        }
        let name_end = b[i..]
            .iter()
            .position(|c| !(c.is_ascii_alphanumeric() || *c == b'_'))
            .map_or(b.len(), |k| i + k);
        let after = skip_blank(b, name_end);
        let is_field = name_end > i && b.get(after) == Some(&b':');
        let v_start = if is_field {
            skip_blank(b, after + 1)
        } else {
            i
        };
        let mut v_end = value_end(b, v_start);
        while v_end > v_start && b[v_end - 1].is_ascii_whitespace() {
            v_end -= 1;
        }
        if is_field && &b[i..name_end] == key.as_bytes() {
            return Some((v_start, v_end));
        }
        i = skip_blank(b, v_end);
        if b.get(i) == Some(&b',') {
            i += 1;
        } else if v_end == v_start {
            return None;
        }
    }
}

/// The span of the value at `path` (field names from the top-level struct), if present.
pub fn value_span(text: &str, path: &[&str]) -> Option<(usize, usize)> {
    let b = text.as_bytes();
    let mut open = skip_blank(b, 0);
    // A named top-level struct `Name(...)`: skip the name.
    while open < b.len() && (b[open].is_ascii_alphanumeric() || b[open] == b'_') {
        open += 1;
    }
    open = skip_blank(b, open);
    if b.get(open) != Some(&b'(') {
        return None;
    }
    let mut span = (open, value_end(b, open));
    for key in path {
        if b.get(span.0) != Some(&b'(') {
            return None;
        }
        span = find_field(b, span.0 + 1, key)?;
    }
    Some(span)
}

/// `text` with the value at `path` replaced by `value`; `None` if the path is not there.
pub fn replace_value(text: &str, path: &[&str], value: &str) -> Option<String> {
    let (a, b) = value_span(text, path)?;
    Some(format!("{}{}{}", &text[..a], value, &text[b..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "// a (comment: with, parens)\n(\n    name: \"x (y), z\",\n    \
        g: (\n        // hip: (not this)\n        a: (hip: (k: 1.0, t: 2.0), knee: (k: 3.0)),\n        \
        s: (hip: 1.0, ankle: 3.58), /* ankle: 9 */\n    ),\n)\n";

    #[test]
    fn replaces_nested_values_and_keeps_comments() {
        let t = replace_value(TEXT, &["g", "a", "hip"], "(k: 5.0, t: 6.0)").unwrap();
        assert!(
            t.contains("a: (hip: (k: 5.0, t: 6.0), knee: (k: 3.0))"),
            "{t}"
        );
        assert!(t.contains("// hip: (not this)") && t.starts_with("// a (comment"));
        let t = replace_value(&t, &["g", "s", "ankle"], "2.5").unwrap();
        assert!(
            t.contains("s: (hip: 1.0, ankle: 2.5), /* ankle: 9 */"),
            "{t}"
        );
        assert_eq!(
            value_span(TEXT, &["name"]).map(|(a, b)| &TEXT[a..b]),
            Some("\"x (y), z\"")
        );
        assert!(replace_value(TEXT, &["g", "b"], "1").is_none());
        assert!(replace_value(TEXT, &["g", "a", "ankle"], "1").is_none());
    }
}
