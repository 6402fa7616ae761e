//! The C sources are templates (`crates/embed/c/`) with `@NAME@` holes.

/// `template` with every `@NAME@` hole replaced by its value, in one pass
/// (a value is never read for holes).
///
/// # Panics
///
/// When a hole has no value: a mistake in this crate, caught by its tests.
pub fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out = String::with_capacity(template.len());
    let mut rest = template;
    while let Some(at) = rest.find('@') {
        out.push_str(&rest[..at]);
        let after = &rest[at + 1..];
        let len = after
            .find(|c: char| !(c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_'))
            .unwrap_or(after.len());
        if len > 0 && after[len..].starts_with('@') {
            let name = &after[..len];
            let value = values
                .iter()
                .find(|(n, _)| *n == name)
                .unwrap_or_else(|| panic!("template hole @{name}@ left unfilled"));
            out.push_str(value.1);
            rest = &after[len + 1..];
        } else {
            out.push('@');
            rest = after;
        }
    }
    out + rest
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fills_every_hole_once() {
        assert_eq!(
            fill("a @X@ b @Y_Z@", &[("X", "@Y_Z@"), ("Y_Z", "2")]),
            "a @Y_Z@ b 2"
        );
        assert_eq!(fill("mail@example, a @ b", &[]), "mail@example, a @ b");
    }

    #[test]
    #[should_panic(expected = "@Y@ left unfilled")]
    fn refuses_an_unfilled_hole() {
        fill("@X@ @Y@", &[("X", "1")]);
    }
}
