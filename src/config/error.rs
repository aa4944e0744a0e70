//! Configuration errors: each names the file, the line (when it can be found), the field path
//! and the bad value; an unknown key or variant also names the closest valid one.

use std::fmt;

/// Where in `pipeline.yaml` an error is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The config file as given on the command line.
    pub file: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        match (self.line, self.column) {
            (Some(l), Some(c)) => write!(f, ": line {l}, column {c}"),
            (Some(l), None) => write!(f, ": line {l}"),
            _ => Ok(()),
        }
    }
}

/// A configuration error.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file cannot be read.
    #[error("{file}: cannot read the config: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// The YAML does not match the schema (syntax, unknown key, wrong type).
    #[error("{at}: {path}: {message}{}", suggestion_text(.suggestion))]
    Schema {
        at: Box<Location>,
        /// Dotted field path, e.g. `profiles.quick.optimiser.population`.
        path: String,
        message: String,
        /// The closest valid key or variant, for a typo.
        suggestion: Option<String>,
    },
    /// A value is well-typed but out of range or inconsistent.
    #[error("{at}: {path}: {message} (got {value})")]
    Invalid {
        at: Box<Location>,
        path: String,
        /// The bad value, as YAML/JSON text.
        value: String,
        message: String,
    },
    /// `--profile` names no profile of the file.
    #[error("{file}: no profile `{name}` (profiles: {}){}", .available.join(", "), suggestion_text(.suggestion))]
    UnknownProfile {
        file: String,
        name: String,
        available: Vec<String>,
        suggestion: Option<String>,
    },
}

fn suggestion_text(s: &Option<String>) -> String {
    match s {
        Some(s) => format!("; did you mean `{s}`?"),
        None => String::new(),
    }
}

impl ConfigError {
    /// The field path the error is about, when there is one.
    pub fn path(&self) -> Option<&str> {
        match self {
            ConfigError::Schema { path, .. } | ConfigError::Invalid { path, .. } => Some(path),
            _ => None,
        }
    }
}

pub use crate::pipeline::suggest::closest;

/// `s` cut to at most `max` bytes (at a character boundary) with what was left out, for error
/// messages that quote a bad value: a 1 MB value is not repeated whole.
pub fn brief(s: &str, max: usize) -> String {
    if s.len() <= max {
        return s.to_string();
    }
    let mut end = max;
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}… ({} bytes in all)", &s[..end], s.len())
}

#[cfg(test)]
mod tests {
    #[test]
    fn brief_cuts_long_values_at_a_character_boundary() {
        assert_eq!(super::brief("abc", 3), "abc");
        assert_eq!(super::brief("ééé", 3), "é… (6 bytes in all)");
    }
}
