//! Line and column of fields in a scenario file, for error messages.
//!
//! The file is parsed twice: once by serde into the schema types (`schema`), and once into
//! toml's spanned document tree, kept here. Validation names a field by its path
//! (`camera[1].look_at.eye`); [`SourceMap::locate`] turns the path into a line and column
//! (the deepest part of the path that exists in the file, so a missing field points at its
//! table), and [`SourceMap::path_at`] turns a parser error's byte offset back into a path.

use crate::error::{Location, ScenarioError};
use std::fmt;
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};

/// One step of a field path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Seg {
    /// A table key.
    Key(String),
    /// An array index.
    Index(usize),
}

/// A field path such as `camera[1].look_at.eye`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct FieldPath(pub Vec<Seg>);

impl FieldPath {
    /// The top level.
    pub fn root() -> Self {
        Self(Vec::new())
    }

    /// This path with a key appended.
    pub fn key(&self, key: &str) -> Self {
        let mut p = self.clone();
        p.0.push(Seg::Key(key.to_string()));
        p
    }

    /// This path with an array index appended.
    pub fn index(&self, i: usize) -> Self {
        let mut p = self.clone();
        p.0.push(Seg::Index(i));
        p
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return write!(f, "(top level)");
        }
        for (i, seg) in self.0.iter().enumerate() {
            match seg {
                Seg::Key(k) if i == 0 => write!(f, "{k}")?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// The spanned document of one scenario file.
pub(crate) struct SourceMap<'a> {
    file: PathBuf,
    text: &'a str,
    root: DeTable<'a>,
}

impl<'a> SourceMap<'a> {
    /// Parses `text` (read from `file`); a syntax error is reported with its line.
    pub fn parse(file: &Path, text: &'a str) -> Result<Self, ScenarioError> {
        match DeTable::parse(text) {
            Ok(root) => Ok(Self {
                file: file.to_path_buf(),
                text,
                root: root.into_inner(),
            }),
            Err(e) => {
                let offset = e.span().map_or(0, |s| s.start);
                let (line, column) = line_column(text, offset);
                Err(ScenarioError::Syntax {
                    at: Location {
                        file: file.to_path_buf(),
                        line,
                        column,
                    },
                    field: "TOML syntax".into(),
                    message: e.message().to_string(),
                })
            }
        }
    }

    /// The file.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// The location of the deepest existing part of `path` (its key where it has one).
    pub fn locate(&self, path: &FieldPath) -> Location {
        let offset = self.offset_of(path).unwrap_or(0);
        let (line, column) = if self.text.is_empty() || path.0.is_empty() {
            (0, 0)
        } else {
            line_column(self.text, offset)
        };
        Location {
            file: self.file.clone(),
            line,
            column,
        }
    }

    /// The location of a byte offset.
    pub fn locate_offset(&self, offset: usize) -> Location {
        let (line, column) = line_column(self.text, offset);
        Location {
            file: self.file.clone(),
            line,
            column,
        }
    }

    fn offset_of(&self, path: &FieldPath) -> Option<usize> {
        let mut best = None;
        let mut value: Option<&DeValue<'a>> = None;
        for (depth, seg) in path.0.iter().enumerate() {
            let found = match seg {
                Seg::Key(k) => {
                    let table = if depth == 0 {
                        Some(&self.root)
                    } else {
                        value.and_then(|v| v.as_table())
                    };
                    table
                        .and_then(|t| t.iter().find(|(key, _)| key.get_ref().as_ref() == k))
                        .map(|(key, v)| {
                            // Prefer the key's position; some forms give keys empty spans.
                            let at = if key.span().is_empty() {
                                v.span().start
                            } else {
                                key.span().start
                            };
                            (at, v.get_ref())
                        })
                }
                Seg::Index(i) => value
                    .and_then(|v| v.as_array())
                    .and_then(|a| a.get(*i))
                    .map(|item| (item.span().start, item.get_ref())),
            };
            match found {
                Some((at, v)) => {
                    best = Some(at);
                    value = Some(v);
                }
                None => break,
            }
        }
        best
    }

    /// The path of the deepest field whose key or value contains byte `offset`.
    pub fn path_at(&self, offset: usize) -> FieldPath {
        let mut path = FieldPath::root();
        descend_table(&self.root, offset, &mut path);
        path
    }
}

fn descend_table(table: &DeTable<'_>, offset: usize, path: &mut FieldPath) {
    for (key, value) in table.iter() {
        let (ks, vs) = (key.span(), value.span());
        let in_key = ks.contains(&offset);
        let in_value = vs.contains(&offset);
        let in_children = contains_deep(value.get_ref(), offset);
        if in_key || in_value || in_children {
            path.0.push(Seg::Key(key.get_ref().to_string()));
            descend_value(value.get_ref(), offset, path);
            return;
        }
    }
}

fn descend_value(value: &DeValue<'_>, offset: usize, path: &mut FieldPath) {
    if let Some(t) = value.as_table() {
        descend_table(t, offset, path);
    } else if let Some(a) = value.as_array() {
        for (i, item) in a.iter().enumerate() {
            if item.span().contains(&offset) || contains_deep(item.get_ref(), offset) {
                path.0.push(Seg::Index(i));
                descend_value(item.get_ref(), offset, path);
                return;
            }
        }
    }
}

fn contains_deep(value: &DeValue<'_>, offset: usize) -> bool {
    if let Some(t) = value.as_table() {
        t.iter().any(|(k, v)| {
            k.span().contains(&offset)
                || v.span().contains(&offset)
                || contains_deep(v.get_ref(), offset)
        })
    } else if let Some(a) = value.as_array() {
        a.iter()
            .any(|v| v.span().contains(&offset) || contains_deep(v.get_ref(), offset))
    } else {
        false
    }
}

/// 1-based line and column (in characters) of byte `offset`.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "name = \"a\"\n\n[[camera]]\nname = \"x\"\n\n[[camera]]\nname = \"y\"\nfx = 3\n[camera.look_at]\neye = [1, 2, 3]\n";

    #[test]
    fn paths_locate_their_keys() {
        let map = SourceMap::parse(Path::new("s.toml"), TEXT).expect("valid toml");
        let p = FieldPath::root().key("camera").index(1).key("fx");
        assert_eq!(map.locate(&p).line, 8);
        let p = FieldPath::root()
            .key("camera")
            .index(1)
            .key("look_at")
            .key("eye");
        assert_eq!(map.locate(&p).line, 10);
        // a missing field points at its table
        let p = FieldPath::root().key("camera").index(0).key("fy");
        assert_eq!(map.locate(&p).line, 3);
        assert_eq!(p.to_string(), "camera[0].fy");
    }

    #[test]
    fn offsets_map_back_to_paths() {
        let map = SourceMap::parse(Path::new("s.toml"), TEXT).expect("valid toml");
        let offset = TEXT.find("fx = 3").expect("present") + 5;
        assert_eq!(map.path_at(offset).to_string(), "camera[1].fx");
        let offset = TEXT.find("[1, 2").expect("present") + 1;
        assert_eq!(map.path_at(offset).to_string(), "camera[1].look_at.eye[0]");
    }

    #[test]
    fn syntax_errors_name_the_line() {
        let e = SourceMap::parse(Path::new("s.toml"), "a = 1\nb = = 2\n")
            .err()
            .expect("bad toml");
        assert!(e.to_string().starts_with("s.toml:2:"), "{e}");
    }

    #[test]
    fn line_columns_count_characters() {
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
        assert_eq!(line_column("", 0), (1, 1));
    }
}
