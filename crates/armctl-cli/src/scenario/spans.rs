//! Where keys are in the file: every key's line and column, for the errors.

use super::*;

/// Every key and array element of the document with its path, the span of its key (for an
/// element: of itself) and of its value.
pub(super) struct Spans {
    pub(super) src: String,
    pub(super) entries: Vec<(String, Range<usize>, Range<usize>)>,
}

impl Spans {
    pub(super) fn new(src: &str) -> Self {
        let mut entries = Vec::new();
        if let Ok(root) = DeTable::parse(src) {
            walk_table(root.get_ref(), "", &mut entries);
        }
        Self {
            src: src.to_string(),
            entries,
        }
    }

    /// The value span of `path`, else its key's, else that of the nearest enclosing path that is
    /// in the file.
    pub(super) fn locate(&self, path: &str) -> Option<Range<usize>> {
        let mut p = path.to_string();
        loop {
            if let Some((_, k, v)) = self.entries.iter().find(|(q, _, _)| *q == p) {
                return Some(if v.start < v.end {
                    v.clone()
                } else {
                    k.clone()
                });
            }
            let cut = p.rfind(['.', '['])?;
            p.truncate(cut);
        }
    }

    /// The path of the innermost key or element whose key or value holds `span`: the value a
    /// type error points at, the key an unknown-field error points at, the table a
    /// missing-field error points at (none for the document itself).
    pub(super) fn path_at(&self, span: &Range<usize>) -> Option<String> {
        if span.is_empty() {
            return None; // the document as a whole
        }
        let inside =
            |r: &Range<usize>| r.start <= span.start && span.end <= r.end && r.start < r.end;
        self.entries
            .iter()
            .filter(|(_, k, v)| inside(k) || inside(v))
            .min_by_key(|(_, k, v)| if inside(k) { 0 } else { v.len() + 1 })
            .map(|(p, _, _)| p.clone())
    }

    pub(super) fn line_col(&self, offset: usize) -> (usize, usize) {
        // bytes, not chars: an offset inside a character cannot panic here
        let before = &self.src.as_bytes()[..offset.min(self.src.len())];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let col = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(before.len(), |i| before.len() - i - 1)
            + 1;
        (line, col)
    }
}

pub(super) fn walk_table(
    t: &DeTable<'_>,
    prefix: &str,
    out: &mut Vec<(String, Range<usize>, Range<usize>)>,
) {
    for (k, v) in t.iter() {
        let path = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        out.push((path.clone(), k.span(), v.span()));
        walk_value(v, &path, out);
    }
}

pub(super) fn walk_value(
    v: &Spanned<DeValue<'_>>,
    path: &str,
    out: &mut Vec<(String, Range<usize>, Range<usize>)>,
) {
    match v.get_ref() {
        DeValue::Table(t) => walk_table(t, path, out),
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                out.push((p.clone(), e.span(), e.span()));
                walk_value(e, &p, out);
            }
        }
        _ => {}
    }
}

/// Builds errors that point into one file.
pub(super) struct Ctx<'a> {
    pub(super) file: &'a Path,
    pub(super) spans: Spans,
}

impl Ctx<'_> {
    pub(super) fn at(
        &self,
        kind: ErrorKind,
        key: &str,
        reason: impl Into<String>,
    ) -> ScenarioError {
        let (line, column) = self
            .spans
            .locate(key)
            .map_or((0, 0), |s| self.spans.line_col(s.start));
        ScenarioError {
            kind,
            file: self.file.to_path_buf(),
            line,
            column,
            key: key.to_string(),
            reason: reason.into(),
        }
    }

    pub(super) fn invalid(&self, key: &str, reason: impl Into<String>) -> ScenarioError {
        self.at(ErrorKind::InvalidValue, key, reason)
    }

    /// A serde error of the file's shape, classified and placed.
    pub(super) fn toml_error(&self, e: &toml::de::Error) -> ScenarioError {
        let msg = e.message().trim().to_string();
        let kind = if msg.starts_with("unknown field") {
            ErrorKind::UnknownKey
        } else if msg.starts_with("invalid type") || msg.starts_with("invalid length") {
            ErrorKind::WrongType
        } else if msg.starts_with("missing field") {
            ErrorKind::MissingKey
        } else if msg.starts_with("unknown variant") || msg.starts_with("invalid value") {
            ErrorKind::InvalidValue
        } else {
            ErrorKind::Syntax
        };
        let span = e.span();
        let (line, column) = span
            .as_ref()
            .map_or((0, 0), |s| self.spans.line_col(s.start));
        let mut key = span
            .and_then(|s| self.spans.path_at(&s))
            .unwrap_or_default();
        match kind {
            ErrorKind::UnknownKey => {
                // the span is the unknown key's own: name it, and say where it sits
                if let Some(name) = between(&msg, "unknown field `", "`") {
                    if !key.ends_with(name) {
                        key = if key.is_empty() {
                            name.to_string()
                        } else {
                            format!("{key}.{name}")
                        };
                    }
                }
            }
            ErrorKind::MissingKey => {
                if let Some(name) = between(&msg, "missing field `", "`") {
                    key = if key.is_empty() {
                        name.to_string()
                    } else {
                        format!("{key}.{name}")
                    };
                }
            }
            _ => {}
        }
        ScenarioError {
            kind,
            file: self.file.to_path_buf(),
            line,
            column,
            key,
            reason: msg,
        }
    }
}

pub(super) fn between<'a>(s: &'a str, open: &str, close: &str) -> Option<&'a str> {
    let start = s.find(open)? + open.len();
    let len = s[start..].find(close)?;
    Some(&s[start..start + len])
}
