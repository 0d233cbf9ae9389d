//! Names and free text of specs: one alphabet for every name that can become a file or
//! directory name (campaigns, vehicles, missions), and no control characters in text that is
//! printed later (a terminal escape in a description must not reach a terminal).

use super::limits::MAX_NAME_LEN;

/// The characters a name may use, for messages.
pub const NAME_ALPHABET: &str = "ASCII letters, digits, `.`, `_` and `-`";

/// Checks a campaign, vehicle or mission name; `kind` ("campaign", "vehicle", …) names it in
/// the message.
///
/// A name is 1 to [`MAX_NAME_LEN`] characters from [`NAME_ALPHABET`], starting with a letter
/// or a digit. Names become file and directory names, so this rules out path separators,
/// `.` and `..`, hidden names, a leading `-` (read as an option), NUL and every control
/// character.
pub fn check_name(kind: &str, name: &str) -> Result<(), String> {
    let rule = format!(
        "a {kind} name becomes a file or directory name, so only {NAME_ALPHABET} are allowed, \
         1 to {MAX_NAME_LEN} of them, starting with a letter or digit"
    );
    let Some(first) = name.chars().next() else {
        return Err(format!("the {kind} name is empty; {rule}"));
    };
    let length = name.chars().count();
    if length > MAX_NAME_LEN {
        return Err(format!(
            "the {kind} name is {length} characters long; at most {MAX_NAME_LEN} are allowed"
        ));
    }
    if let Some(bad) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-')))
    {
        return Err(format!(
            "\"{}\" contains {}; {rule}",
            printable(name),
            describe_char(bad)
        ));
    }
    if !first.is_ascii_alphanumeric() {
        return Err(format!(
            "\"{}\" starts with {}; {rule} (no hidden names, no `..`, no leading `-`)",
            printable(name),
            describe_char(first)
        ));
    }
    Ok(())
}

/// Checks free text that is printed later (a description): every character but the line
/// feed and the tab must be printable, so control characters (C0, DEL, C1), among them the
/// ESC of terminal escape sequences, are refused. A carriage return is allowed only as part
/// of a CRLF line break (a multi-line string of a file saved with Windows line endings).
pub fn check_text(text: &str) -> Result<(), String> {
    let mut chars = text.chars().peekable();
    let mut bad = None;
    let mut i = 0;
    while let Some(c) = chars.next() {
        i += 1;
        let crlf = c == '\r' && chars.peek() == Some(&'\n');
        if c.is_control() && !matches!(c, '\n' | '\t') && !crlf {
            bad = Some((i - 1, c));
            break;
        }
    }
    match bad {
        Some((i, c)) => Err(format!(
            "contains {} at character {}; only printable text, line breaks (\\n) and tabs \
             are allowed",
            describe_char(c),
            i + 1
        )),
        None => Ok(()),
    }
}

/// `s` with every control character written as a `\u{…}` escape, for quoting user text in
/// messages.
pub fn printable(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c.is_control() {
            out.push_str(&format!("\\u{{{:x}}}", u32::from(c)));
        } else {
            out.push(c);
        }
    }
    out
}

/// A character for a message: `'x'` when printable, else its code point (`U+001B`).
fn describe_char(c: char) -> String {
    if c.is_control() {
        format!("the control character U+{:04X}", u32::from(c))
    } else if c == ' ' {
        "a space".to_string()
    } else {
        format!("{c:?}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        for ok in [
            "a",
            "sphere-cone-45",
            "mc_dispersed.v1",
            "9x",
            &"n".repeat(128),
        ] {
            assert_eq!(check_name("vehicle", ok), Ok(()), "{ok}");
        }
        for bad in [
            "",
            ".",
            "..",
            "../x",
            "a/b",
            ".hidden",
            "-rf",
            "_x",
            "a b",
            "a\0b",
            "x\u{1b}[31m",
            "é",
            &"n".repeat(129),
        ] {
            assert!(check_name("vehicle", bad).is_err(), "{bad:?}");
        }
        let e = check_name("campaign", "a\u{1b}b").unwrap_err();
        assert!(
            e.contains("\"a\\u{1b}b\" contains the control character U+001B"),
            "{e}"
        );
        assert!(!e.contains('\u{1b}'));
    }

    #[test]
    fn text() {
        assert_eq!(check_text("two\nlines\tand a tab, ünïcode"), Ok(()));
        let e = check_text("red \u{1b}[31m").unwrap_err();
        assert!(e.contains("U+001B at character 5"), "{e}");
        assert!(check_text("c1 \u{9b}").is_err());
        assert_eq!(check_text("crlf\r\nline"), Ok(()));
        assert!(check_text("cr\rover").is_err());
        assert!(check_text("cr at the end\r").is_err());
        assert_eq!(printable("a\u{7}b\u{9b}"), "a\\u{7}b\\u{9b}");
    }
}
