//! Writing C: exact floating-point literals and table rows.

use std::fmt::Write;

/// A C99 hexadecimal floating literal of `x` (finite): exact on every
/// compiler, where a decimal one relies on the compiler rounding right.
pub fn hex(x: f64) -> String {
    assert!(x.is_finite(), "{x} has no C literal");
    let bits = x.to_bits();
    let sign = if bits >> 63 == 1 { "-" } else { "" };
    let exponent = (bits >> 52 & 0x7ff) as i64;
    let mantissa = bits & ((1 << 52) - 1);
    let digits = format!("{mantissa:013x}");
    let digits = digits.trim_end_matches('0');
    let point = if digits.is_empty() {
        String::new()
    } else {
        format!(".{digits}")
    };
    match exponent {
        0 if mantissa == 0 => format!("{sign}0x0p+0"),
        0 => format!("{sign}0x0{point}p-1022"),
        _ => format!("{sign}0x1{point}p{:+}", exponent - 1023),
    }
}

/// One row of an initializer per observation, `{a, b, ...}, /* o */`.
pub fn rows<T>(out: &mut String, rows: &[T], cells: impl Fn(&T) -> Vec<String>) {
    for (o, row) in rows.iter().enumerate() {
        let _ = writeln!(out, "    {{{}}}, /* {o:#x} */", cells(row).join(", "));
    }
}

/// A flat initializer, `per_line` values a line.
pub fn list(out: &mut String, values: &[String], per_line: usize) {
    for chunk in values.chunks(per_line) {
        let _ = writeln!(out, "    {},", chunk.join(", "));
    }
}

/// `text` wrapped to lines of a C comment (joined by `\n * `).
pub fn comment_lines(text: &str) -> String {
    let mut lines: Vec<String> = vec![String::new()];
    for word in text.split_whitespace() {
        let line = lines.last_mut().expect("a line");
        if !line.is_empty() && line.len() + 1 + word.len() > 72 {
            lines.push(word.to_string());
        } else {
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
    }
    lines.join("\n * ")
}

/// `1,234,567` for figures people read.
pub fn grouped(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_literals_are_exact() {
        assert_eq!(hex(1.0), "0x1p+0");
        assert_eq!(hex(-0.0), "-0x0p+0");
        assert_eq!(hex(6_755_399_441_055_744.0), "0x1.8p+52");
        assert_eq!(hex(std::f64::consts::LOG2_E), "0x1.71547652b82fep+0");
        assert_eq!(hex(f64::from_bits(1)), "0x0.0000000000001p-1022");
        assert_eq!(hex(-0.01), "-0x1.47ae147ae147bp-7");
    }

    #[test]
    fn comments_wrap() {
        let text = "word ".repeat(30);
        let lines = comment_lines(&text);
        assert!(lines.split("\n * ").all(|l| l.len() <= 72));
        assert_eq!(lines.matches("word").count(), 30);
    }

    #[test]
    fn grouped_thousands() {
        assert_eq!(grouped(7), "7");
        assert_eq!(grouped(8_448), "8,448");
        assert_eq!(grouped(1_179_648), "1,179,648");
    }
}
