//! The one spec front-end, for campaign and mission specs alike: TOML text → toml's spanned
//! document tree → serde structs (shape and types), with every error a [`SpecError`] that
//! names the file, the line and column, the dotted field and what is allowed.
//!
//! The tree is kept after deserializing, so that the validation pass that follows (the domain
//! rules, hand-written per spec kind) locates its errors by field path alone: the serde structs
//! carry plain values, not spans. serde's own messages (unknown fields, wrong types) are
//! rewritten here into the project's wording, with a "did you mean" from [`suggestion`].

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Deserialize;
use toml::de::{DeTable, DeValue, ValueDeserializer};
use toml::Spanned;

use super::file::line_column;
use super::names::printable;

/// Why a spec was rejected: where (file, 1-based line and column, dotted field path) and what is
/// wrong, including what would be allowed.
///
/// Displayed as `path:line:column: `field`: message`, leaving out the parts that are unknown.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpecError {
    /// The spec file.
    pub path: PathBuf,
    /// 1-based line of the offending key or value, if known.
    pub line: Option<usize>,
    /// 1-based column (in characters) of the offending key or value, if known.
    pub column: Option<usize>,
    /// Dotted path of the offending field, e.g. `factors.alpha_deg.count` or `vehicles[2]`.
    pub field: Option<String>,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl SpecError {
    /// The documented exit code: a spec that does not validate is bad input.
    pub fn exit_code(&self) -> i32 {
        crate::exit::USAGE
    }
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
        }
        f.write_str(": ")?;
        if let Some(field) = &self.field {
            write!(f, "`{field}`: ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for SpecError {}

/// What a spec kind adds to the generic messages.
pub trait Vocabulary {
    /// Advice for `key`, not allowed in the table `table` (dotted path, empty at the top
    /// level), given instead of a "did you mean".
    fn hint(&self, _table: &str, _key: &str) -> Option<String> {
        None
    }
    /// Where a key that is not allowed here belongs instead, if it is a key of another table.
    fn home(&self, _key: &str) -> Option<&'static str> {
        None
    }
    /// What the value of `field` should be, in words, when it has the wrong type.
    fn expected(&self, _field: &str) -> Option<String> {
        None
    }
}

/// The closest of `allowed` to `given`, if it is close enough to be a likely typo.
pub fn suggestion<'n>(given: &str, allowed: &[&'n str]) -> Option<&'n str> {
    let limit = (given.chars().count() / 3).clamp(1, 3);
    allowed
        .iter()
        // Optimal string alignment: a swap of two neighbours counts as one edit.
        .map(|a| (strsim::osa_distance(given, a), *a))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, a)| a)
}

/// `a`, `b`, `c`
pub fn backticked(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// "a", "b", "c"
pub fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

type Val<'t> = Spanned<DeValue<'t>>;

/// A parsed spec: its text, where it came from, and its spanned tree.
pub struct Document<'t> {
    path: &'t Path,
    text: &'t str,
    root: Val<'t>,
    vocabulary: &'t dyn Vocabulary,
}

impl<'t> Document<'t> {
    /// Parses `text` (from `path`, used in messages only); a TOML syntax error, a duplicate key
    /// among them, is a [`SpecError`].
    pub fn parse(
        text: &'t str,
        path: &'t Path,
        vocabulary: &'t dyn Vocabulary,
    ) -> Result<Self, SpecError> {
        let mut doc = Document {
            path,
            text,
            root: Spanned::new(0..text.len(), DeValue::Table(DeTable::default())),
            vocabulary,
        };
        let root = DeTable::parse(text).map_err(|e| doc.syntax_error(&e))?;
        doc.root = Spanned::new(root.span(), DeValue::Table(root.into_inner()));
        Ok(doc)
    }

    /// The file the spec came from.
    pub fn path(&self) -> &'t Path {
        self.path
    }

    /// The spec's text.
    pub fn text(&self) -> &'t str {
        self.text
    }

    /// The document as the serde structs `T` (shape and types). Unknown keys, wrong types and
    /// the checks of `T`'s own `Deserialize` are reported with the field they concern.
    pub(crate) fn deserialize<T: DeserializeOwned>(&self) -> Result<T, SpecError> {
        T::deserialize(ValueDeserializer::from(self.root.clone())).map_err(|e| self.serde_error(&e))
    }

    /// Whether `field` is written in the spec.
    pub fn has(&self, field: &str) -> bool {
        self.lookup(field).is_some()
    }

    /// The keys written in the table `field` (empty: the top level), in document order, with
    /// the spans of the keys.
    pub fn keys(&self, field: &str) -> Vec<(String, Range<usize>)> {
        let table = if field.is_empty() {
            Some(&self.root)
        } else {
            self.lookup(field).map(|(_, v)| v)
        };
        let Some(DeValue::Table(t)) = table.map(|v| v.get_ref()) else {
            return Vec::new();
        };
        let mut keys: Vec<_> = t
            .iter()
            .map(|(k, _)| (k.get_ref().to_string(), k.span()))
            .collect();
        keys.sort_by_key(|(_, span)| span.start);
        keys
    }

    /// An error at `span`.
    pub fn err(&self, span: Range<usize>, field: &str, message: impl Into<String>) -> SpecError {
        let (line, column) = line_column(self.text, span.start);
        SpecError {
            path: self.path.to_path_buf(),
            line: Some(line),
            column: Some(column),
            field: (!field.is_empty()).then(|| printable(field)),
            message: message.into(),
        }
    }

    /// An error about the value of `field`, at that value (or, if it is not written, at the
    /// nearest table around it that is).
    pub fn at(&self, field: &str, message: impl Into<String>) -> SpecError {
        self.err(self.value_span(field), field, message)
    }

    /// An error about `field` as a key (a key that does not apply, or is given twice), at the
    /// key.
    pub(crate) fn at_key(&self, field: &str, message: impl Into<String>) -> SpecError {
        self.err(self.key_span(field), field, message)
    }

    /// A required `key` missing from the table `table`: at the table (its header), naming the
    /// key.
    pub fn missing(&self, table: &str, key: &str, message: impl Into<String>) -> SpecError {
        self.err(self.value_span(table), &join(table, key), message)
    }

    /// The line of `field`'s key (1 if it is not written).
    pub(crate) fn line_of(&self, field: &str) -> usize {
        let span = self.lookup(field).map_or(0..0, |(key, _)| key);
        line_column(self.text, span.start).0
    }

    /// The source text of `field`'s value, shortened, for messages.
    pub fn snippet(&self, field: &str) -> String {
        self.snippet_at(self.value_span(field))
    }

    /// The value `given` of `field`, which must be one of `allowed`.
    pub fn choice<'n>(
        &self,
        field: &str,
        given: &str,
        allowed: &[&'n str],
    ) -> Result<&'n str, SpecError> {
        allowed
            .iter()
            .find(|a| **a == given)
            .copied()
            .ok_or_else(|| {
                let hint = suggestion(given, allowed)
                    .map(|a| format!(" (did you mean \"{a}\"?)"))
                    .unwrap_or_default();
                self.at(
                    field,
                    format!(
                        "unknown value \"{}\"{hint}; allowed: {}",
                        printable(given),
                        quoted(allowed)
                    ),
                )
            })
    }

    /// Refuses every key of the table `table` that is not in `allowed`: the check for the
    /// tables whose keys depend on a value in them (a distribution's keys on its kind). `hint`
    /// advises on a refused key before the vocabulary does.
    pub(crate) fn check_keys(
        &self,
        table: &str,
        allowed: &[&str],
        hint: impl Fn(&str) -> Option<String>,
    ) -> Result<(), SpecError> {
        match self
            .keys(table)
            .into_iter()
            .find(|(k, _)| !allowed.contains(&k.as_str()))
        {
            Some((key, span)) => Err(self.unknown_field(span, table, &key, allowed, hint(&key))),
            None => Ok(()),
        }
    }

    fn unknown_field(
        &self,
        span: Range<usize>,
        table: &str,
        key: &str,
        allowed: &[&str],
        hint: Option<String>,
    ) -> SpecError {
        let mut message = format!("unknown field `{}`", printable(key));
        if let Some(h) = hint.or_else(|| self.vocabulary.hint(table, key)) {
            message.push_str("; ");
            message.push_str(&h);
        } else if let Some(s) = suggestion(key, allowed) {
            message.push_str(&format!(" (did you mean `{s}`?)"));
        } else if let Some(home) = self.vocabulary.home(key) {
            message.push_str(&format!(" (it belongs in {home})"));
        }
        let place = if table.is_empty() {
            "at the top level".to_string()
        } else {
            format!("in `{}`", printable(table))
        };
        message.push_str(&format!("; allowed {place}: {}", backticked(allowed)));
        self.err(span, &join(table, key), message)
    }

    /// serde's message, in the project's words.
    fn serde_error(&self, e: &toml::de::Error) -> SpecError {
        let span = e.span().unwrap_or(0..0);
        let field = self.path_at(span.start);
        let message = e.message().trim_end();
        if let Some((key, allowed)) = unknown_field(message) {
            let table = field
                .strip_suffix(&key)
                .map(|t| t.strip_suffix('.').unwrap_or(t))
                .unwrap_or(&field);
            let allowed: Vec<&str> = allowed.iter().map(|s| s.as_str()).collect();
            return self.unknown_field(span, table, &key, &allowed, None);
        }
        if let Some(what) = match message {
            "floating-point number overflowed" => Some("numbers (at most about 1.8e308)"),
            "integer number overflowed" => Some("integers"),
            _ => None,
        } {
            let given = self.snippet_at(span.clone());
            return self.err(
                span,
                &field,
                format!("`{given}` is beyond the range of {what}"),
            );
        }
        if let Some(rest) = message.strip_prefix("invalid type: ") {
            let serde_expected = rest.rsplit_once(", expected ").map_or("", |(_, x)| x);
            if rest.starts_with("integer ") && serde_expected == "f64" {
                // serde reads integers beyond 64 bits into no float.
                return self.err(
                    span.clone(),
                    &field,
                    format!(
                        "`{}` is an integer too large to read exactly; write it as a float \
                         (with a decimal point or an exponent)",
                        self.snippet_at(span)
                    ),
                );
            }
            let expected = self
                .vocabulary
                .expected(&field)
                .unwrap_or_else(|| in_words(serde_expected).to_string());
            return self.type_error(span, &field, &expected);
        }
        self.err(span, &field, printable(message))
    }

    /// `field` of the wrong type: what was expected, what was found.
    fn type_error(&self, span: Range<usize>, field: &str, expected: &str) -> SpecError {
        let found = self
            .lookup(field)
            .map_or("value", |(_, v)| v.get_ref().type_str());
        let article = if found == "integer" || found == "array" {
            "an"
        } else {
            "a"
        };
        self.err(
            span.clone(),
            field,
            format!(
                "wrong type: expected {expected}, found {article} {found} `{}`",
                self.snippet_at(span)
            ),
        )
    }

    fn snippet_at(&self, span: Range<usize>) -> String {
        let raw = self.text.get(span).unwrap_or("");
        let first_line = raw.lines().next().unwrap_or("");
        let mut s: String = first_line.chars().take(40).collect();
        if s.len() < raw.len() {
            s.push('…');
        }
        printable(&s)
    }

    fn syntax_error(&self, e: &toml::de::Error) -> SpecError {
        let span = e.span().unwrap_or(0..0);
        let mut err = self.err(
            span.clone(),
            "",
            format!("TOML syntax error: {}", printable(e.message())),
        );
        if e.message() == "duplicate key" {
            if let Some(key) = self.text.get(span.clone()) {
                // The tables around the duplicate, from a best-effort parse.
                let (tree, _) = DeTable::parse_recoverable(self.text);
                let root = Spanned::new(0..self.text.len(), DeValue::Table(tree.into_inner()));
                let outer = path_at(&root, span.start);
                let key_name = key.trim_matches(['"', '\'']);
                // The best-effort tree may hold the duplicate itself.
                let last = outer.rsplit('.').next().unwrap_or("");
                err.field = Some(printable(&if outer.is_empty() {
                    key_name.to_string()
                } else if last == key_name {
                    outer.to_string()
                } else {
                    format!("{outer}.{key_name}")
                }));
                err.message = format!(
                    "TOML syntax error: duplicate key `{}`; each key (and each [table]) may \
                     appear only once",
                    printable(key)
                );
            }
        }
        err
    }

    /// The span of `field`'s key (of an array element: the element), or, if it is not written,
    /// of the nearest written table around it.
    pub(crate) fn key_span(&self, field: &str) -> Range<usize> {
        match self.lookup(field) {
            Some((key, _)) => key,
            None => self.value_span(field),
        }
    }

    /// The span of `field`'s value, or of the nearest written table around it (the whole
    /// document at worst).
    pub(crate) fn value_span(&self, field: &str) -> Range<usize> {
        let mut f = field;
        loop {
            if f.is_empty() {
                return self.root.span();
            }
            if let Some((_, v)) = self.lookup(f) {
                return v.span();
            }
            f = parent(f);
        }
    }

    /// The span of the key (or array element) and the value at the dotted `field` path.
    fn lookup(&self, field: &str) -> Option<(Range<usize>, &Val<'t>)> {
        let mut cur = &self.root;
        let mut key = None;
        for seg in field.split('.') {
            let (name, indices) = match seg.find('[') {
                Some(i) => (&seg[..i], &seg[i..]),
                None => (seg, ""),
            };
            let DeValue::Table(t) = cur.get_ref() else {
                return None;
            };
            let (k, v) = t.get_key_value(name)?;
            key = Some(k.span());
            cur = v;
            for index in indices.split_terminator(']') {
                let i: usize = index.strip_prefix('[')?.parse().ok()?;
                let DeValue::Array(a) = cur.get_ref() else {
                    return None;
                };
                cur = a.get(i)?;
                key = Some(cur.span());
            }
        }
        Some((key?, cur))
    }

    /// The dotted path of the deepest key or value whose span contains `offset`.
    fn path_at(&self, offset: usize) -> String {
        path_at(&self.root, offset)
    }
}

/// `table.key`, or `key` at the top level.
fn join(table: &str, key: &str) -> String {
    if table.is_empty() {
        key.to_string()
    } else {
        format!("{table}.{key}")
    }
}

/// The table (or array) around `field`: `a.b` for `a.b.c` and `a.b[2]`.
fn parent(field: &str) -> &str {
    match field.rfind(['.', '[']) {
        Some(i) => &field[..i],
        None => "",
    }
}

/// The key and the allowed keys of serde's "unknown field `k`, expected one of `a`, `b`" (the
/// key as written, which may hold a backtick itself).
fn unknown_field(message: &str) -> Option<(String, Vec<String>)> {
    let rest = message.strip_prefix("unknown field `")?;
    let (key, allowed) = match rest.rfind("`, expected ") {
        Some(i) => (&rest[..i], &rest[i + "`, expected ".len()..]),
        None => (rest.strip_suffix("`, there are no fields")?, ""),
    };
    let allowed = allowed
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect();
    Some((key.to_string(), allowed))
}

/// serde's name of an expected type, in words.
fn in_words(serde_expected: &str) -> &str {
    match serde_expected {
        "f64" | "f32" => "a number",
        "i128" | "i64" | "u64" | "u32" | "u16" | "u8" => "an integer",
        "a boolean" => "a boolean (true or false)",
        "a sequence" => "an array",
        "a string" => "a string",
        x if x.starts_with("struct ") || x == "a map" => "a table",
        x => x,
    }
}

/// The path (dotted keys and `[index]`es) of the deepest key or value inside `val` whose span
/// contains `offset`; empty if there is none.
pub(crate) fn path_at(val: &Val<'_>, offset: usize) -> String {
    fn hit(span: Range<usize>, offset: usize) -> bool {
        span.start <= offset && offset < span.end.max(span.start + 1)
    }
    // Depth first, children before their parent: the tables of `[a.b]` headers and the
    // elements of `[[a]]` arrays span only their headers, not the keys inside them.
    fn walk(val: &Val<'_>, offset: usize, path: &mut String) -> bool {
        let len = path.len();
        match val.get_ref() {
            DeValue::Table(t) => {
                for (k, v) in t.iter() {
                    path.push('.');
                    path.push_str(k.get_ref());
                    if walk(v, offset, path) || hit(k.span(), offset) || hit(v.span(), offset) {
                        return true;
                    }
                    path.truncate(len);
                }
            }
            DeValue::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    path.push_str(&format!("[{i}]"));
                    if walk(v, offset, path) || hit(v.span(), offset) {
                        return true;
                    }
                    path.truncate(len);
                }
            }
            _ => {}
        }
        false
    }
    let mut path = String::new();
    walk(val, offset, &mut path);
    path.strip_prefix('.').unwrap_or(&path).to_string()
}

/// The keys of the serde struct `T`, as its derived `Deserialize` names them (in declaration
/// order): the one list of a table's keys, for messages about keys that belong elsewhere.
pub fn fields_of<T: DeserializeOwned>() -> &'static [&'static str] {
    /// Stops at the struct and keeps its field list.
    struct Fields;
    #[derive(Debug)]
    struct Found(&'static [&'static str]);
    impl fmt::Display for Found {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("fields")
        }
    }
    impl std::error::Error for Found {}
    impl serde::de::Error for Found {
        fn custom<M: fmt::Display>(_: M) -> Self {
            Found(&[])
        }
    }
    impl<'de> serde::Deserializer<'de> for Fields {
        type Error = Found;
        fn deserialize_any<V: serde::de::Visitor<'de>>(self, _: V) -> Result<V::Value, Found> {
            Err(Found(&[]))
        }
        fn deserialize_struct<V: serde::de::Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Found> {
            Err(Found(fields))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
            byte_buf option unit unit_struct newtype_struct seq tuple tuple_struct map enum
            identifier ignored_any
        }
    }
    match T::deserialize(Fields) {
        Err(Found(fields)) => fields,
        Ok(_) => &[],
    }
}

/// `#[serde(default, deserialize_with = "table")]` on an `Option<T>` field whose value is a
/// table: serde's derived structs also read an array, by position (`target = [1, 2, 3, 4]`
/// would be a target); this refuses it as the wrong type.
pub fn table<'de, D: serde::Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
) -> Result<Option<T>, D::Error> {
    Table::deserialize(d).map(|t| Some(t.0))
}

/// As [`table`], for an array of tables (`[[vehicle]]`).
pub fn tables<'de, D: serde::Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
) -> Result<Option<Vec<T>>, D::Error> {
    Vec::<Table<T>>::deserialize(d).map(|v| Some(v.into_iter().map(|t| t.0).collect()))
}

/// A table, never an array.
struct Table<T>(T);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Table<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for V<T> {
            type Value = Table<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a table")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Table<T>, A::Error> {
                T::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(Table)
            }
        }
        d.deserialize_map(V(std::marker::PhantomData))
    }
}

/// A value that is one thing or a list of them (`law = "apollo"` or `law = ["apollo", …]`).
#[derive(Clone, Debug, PartialEq)]
pub enum OneOrMany<T> {
    One(T),
    Many(Vec<T>),
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for OneOrMany<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // Not `#[serde(untagged)]`: that buffers the value and loses the element's span and
        // its error.
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for V<T> {
            type Value = OneOrMany<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a value or an array of values")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
                T::deserialize(serde::de::value::StrDeserializer::<E>::new(v)).map(OneOrMany::One)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Self::Value, A::Error> {
                let mut items = Vec::new();
                while let Some(x) = seq.next_element()? {
                    items.push(x);
                }
                Ok(OneOrMany::Many(items))
            }
        }
        d.deserialize_any(V(std::marker::PhantomData))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// No additions.
    struct Plain;
    impl Vocabulary for Plain {}

    #[test]
    fn serde_messages_are_read() {
        assert_eq!(
            unknown_field("unknown field `sede`, expected one of `name`, `seed`"),
            Some(("sede".into(), vec!["name".into(), "seed".into()]))
        );
        assert_eq!(
            unknown_field("unknown field `x`, there are no fields"),
            Some(("x".into(), vec![]))
        );
        assert_eq!(
            unknown_field("unknown field `a`b`, expected `x` or `y`"),
            Some(("a`b".into(), vec!["x".into(), "y".into()]))
        );
        assert_eq!(parent("a.b[2]"), "a.b");
        assert_eq!(parent("a.b.c"), "a.b");
        assert_eq!(parent("a"), "");
    }

    #[test]
    fn fields_are_found_by_path() {
        let text = "a = 1\n[[v]]\nx = [1, [2, 3]]\n";
        let doc = Document::parse(text, Path::new("t"), &Plain).unwrap();
        assert_eq!(doc.line_of("v[0].x"), 3);
        assert_eq!(doc.snippet("v[0].x[1][0]"), "2");
        assert_eq!(doc.at("v[0].y", "m").line, Some(2)); // the [[v]] header
        assert_eq!(doc.at("z", "m").line, Some(1));
        assert!(!doc.has("v[1]"));
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        #[allow(dead_code)]
        a: Option<f64>,
        #[allow(dead_code)]
        b: Option<f64>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Outer {
        #[serde(default, deserialize_with = "table")]
        t: Option<Inner>,
        #[allow(dead_code)]
        law: Option<OneOrMany<String>>,
    }

    fn outer(text: &str) -> Result<Outer, SpecError> {
        Document::parse(text, Path::new("t"), &Plain)?.deserialize()
    }

    #[test]
    fn tables_are_tables_and_messages_are_ours() {
        assert!(outer("t = { a = 1 }").unwrap().t.is_some());
        // serde's derived struct alone would read `[1, 2]` as a = 1, b = 2.
        let e = outer("t = [1, 2]").unwrap_err();
        assert_eq!(e.field.as_deref(), Some("t"));
        assert_eq!(
            e.message,
            "wrong type: expected a table, found an array `[1, 2]`"
        );
        let e = outer("t = { a = 1, bb = 2 }").unwrap_err();
        assert_eq!(e.field.as_deref(), Some("t.bb"));
        assert_eq!(
            e.message,
            "unknown field `bb` (did you mean `b`?); allowed in `t`: `a`, `b`"
        );
        assert_eq!(e.column, Some(14));
        let e = outer("[t]\nb = \"x\"").unwrap_err();
        assert_eq!((e.line, e.column), (Some(2), Some(5)));
        assert_eq!(
            e.message,
            "wrong type: expected a number, found a string `\"x\"`"
        );
        let one = outer("law = \"a\"").unwrap().law;
        assert_eq!(one, Some(OneOrMany::One("a".into())));
        let many = outer("law = [\"a\", \"b\"]").unwrap().law;
        assert_eq!(many, Some(OneOrMany::Many(vec!["a".into(), "b".into()])));
        let e = outer("law = [\"a\", 2]").unwrap_err();
        assert_eq!(e.field.as_deref(), Some("law[1]"));
        assert_eq!(fields_of::<Outer>(), ["t", "law"]);
    }

    #[test]
    fn path_at_finds_nested_keys() {
        let text = "[[vehicle]]\nname = \"a\"\n[vehicle.parachutes.main]\nc_d = \"x\"\n";
        let doc = Document::parse(text, Path::new("t"), &Plain).unwrap();
        let offset = "[[vehicle]]\nname = \"a\"\n[vehicle.parachutes.main]\nc_d = ".len();
        assert_eq!(doc.path_at(offset), "vehicle[0].parachutes.main.c_d");
    }
}
