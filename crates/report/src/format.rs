//! Number formats, Markdown tables and CSV text.

/// Longest failure reason shown in a Markdown cell (characters).
pub const REASON_CHARS: usize = 80;

/// `x` with 3 significant digits (no exponent), `∞` for +∞, `−∞` for −∞, `—` for NaN.
pub fn sig3(x: f64) -> String {
    if x.is_nan() {
        return "—".into();
    }
    if x.is_infinite() {
        return if x > 0.0 {
            "∞".into()
        } else {
            "−∞".into()
        };
    }
    if x == 0.0 {
        return "0".into();
    }
    let magnitude = x.abs().log10().floor() as i32;
    let decimals = (2 - magnitude).max(0) as usize;
    let text = format!("{x:.decimals$}");
    // Rounding may carry into a new digit (9.996 → 10.00): one decimal less.
    let rounded: f64 = text.parse().unwrap_or(x);
    if decimals > 0 && rounded.abs() >= 10f64.powi(magnitude + 1) {
        format!("{x:.prec$}", prec = decimals - 1)
    } else {
        text
    }
}

/// `x` rounded to a whole number, `∞` for +∞.
pub fn whole(x: f64) -> String {
    if x.is_infinite() && x > 0.0 {
        "∞".into()
    } else if x.is_nan() {
        "—".into()
    } else {
        format!("{x:.0}")
    }
}

/// `x` in CSV: the shortest text that reads back to the same `f64`; `inf`, `-inf`.
pub fn csv_number(x: f64) -> String {
    if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x}")
    }
}

/// An optional number in CSV (empty for `None`).
pub fn csv_opt(x: Option<f64>) -> String {
    x.map(csv_number).unwrap_or_default()
}

/// `text` shortened to [`REASON_CHARS`] characters (with `…`), on one line.
pub fn truncate(text: &str) -> String {
    let one_line: String = text.split_whitespace().collect::<Vec<_>>().join(" ");
    if one_line.chars().count() <= REASON_CHARS {
        one_line
    } else {
        let cut: String = one_line.chars().take(REASON_CHARS - 1).collect();
        format!("{cut}…")
    }
}

/// `text` safe inside a Markdown table cell (pipes escaped, one line).
pub fn md_cell(text: &str) -> String {
    text.replace('|', "\\|").replace(['\n', '\r'], " ")
}

/// A Markdown table.
pub fn markdown_table(header: &[&str], rows: &[Vec<String>]) -> String {
    let line = |cells: Vec<String>| format!("| {} |\n", cells.join(" | "));
    let mut out = line(header.iter().map(|h| md_cell(h)).collect());
    out.push_str(&line(header.iter().map(|_| "---".to_string()).collect()));
    for r in rows {
        out.push_str(&line(r.iter().map(|c| md_cell(c)).collect()));
    }
    out
}

/// One CSV field, quoted when it holds a comma, a quote or a line break.
pub fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// A CSV file's text: the header line, then the rows.
pub fn csv_text(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut out = header.join(",");
    out.push('\n');
    for r in rows {
        let fields: Vec<String> = r.iter().map(|f| csv_field(f)).collect();
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

/// A JSON value as plain text (strings without quotes).
pub fn value_text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A file-name-safe form of `name`: characters other than ASCII letters, digits, `.`, `-`
/// and `_` become `_`.
pub fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_significant_digits() {
        assert_eq!(sig3(123.456), "123");
        assert_eq!(sig3(12.3456), "12.3");
        assert_eq!(sig3(0.012345), "0.0123");
        assert_eq!(sig3(1234.5), "1234");
        assert_eq!(sig3(9.996), "10.0");
        assert_eq!(sig3(0.0), "0");
        assert_eq!(sig3(-2.5), "-2.50");
        assert_eq!(sig3(f64::INFINITY), "∞");
        assert_eq!(sig3(0.09996), "0.100");
        assert_eq!(sig3(99.96), "100");
        assert_eq!(whole(12.4), "12");
        assert_eq!(whole(12.6), "13");
    }

    #[test]
    fn csv_and_markdown_escape() {
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(csv_number(f64::INFINITY), "inf");
        assert_eq!(csv_number(0.1), "0.1");
        assert_eq!(md_cell("a|b\nc"), "a\\|b c");
        assert_eq!(truncate(&"x".repeat(100)).chars().count(), REASON_CHARS);
        assert_eq!(file_stem("rapier.fetch push/1"), "rapier.fetch_push_1");
    }
}
