//! The data files of `data/` as tables: a CSV file (header row, `,`-separated, `"`-quoted
//! fields) read with the `csv` crate into rows of text fields, and the typed errors that name
//! the file, the line, the column and the bad value ([`DataError`]). The outlines
//! ([`super::outlines`]) and the empirical overlays (`figures::empirical`) both read theirs here.

/// A malformed data file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DataError {
    #[error("{file}: line 1: missing column `{column}`{hint}")]
    MissingColumn {
        file: String,
        column: String,
        hint: String,
    },
    #[error("{file}: line {line}: expected {expected} fields, found {found}")]
    FieldCount {
        file: String,
        line: usize,
        expected: usize,
        found: usize,
    },
    #[error("{file}: line {line}: column `{column}`: {reason} (got `{value}`)")]
    Value {
        file: String,
        line: usize,
        column: String,
        value: String,
        reason: String,
    },
    #[error("{file}: {reason}")]
    File { file: String, reason: String },
}

/// A CSV table: the header and the rows (blank lines skipped), with the file name for errors.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The file name used in errors.
    pub file: String,
    /// Column names, trimmed.
    pub header: Vec<String>,
    /// Fields, untrimmed, each row as long as the header.
    pub rows: Vec<Vec<String>>,
    /// The file's line number of each row (for errors).
    pub lines: Vec<usize>,
}

impl Table {
    /// Parse `bytes` (the file `file`), requiring the columns `required`.
    pub fn parse(file: &str, bytes: &[u8], required: &[&str]) -> Result<Table, DataError> {
        let bad = |reason: String| DataError::File {
            file: file.into(),
            reason,
        };
        std::str::from_utf8(bytes).map_err(|e| bad(format!("not UTF-8: {e}")))?;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .from_reader(bytes);
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| bad(e.to_string()))?
            .iter()
            .map(|h| h.trim().to_string())
            .collect();
        if header.iter().all(String::is_empty) {
            return Err(bad("empty file".into()));
        }
        let mut t = Table {
            file: file.into(),
            header,
            rows: Vec::new(),
            lines: Vec::new(),
        };
        for c in required {
            t.column(c, "")?;
        }
        for record in reader.records() {
            let record = record.map_err(|e| bad(e.to_string()))?;
            let line = record
                .position()
                .map_or(0, |p| line_of(bytes, p.byte() as usize));
            if record.len() == 1 && record[0].trim().is_empty() {
                continue;
            }
            if record.len() != t.header.len() {
                return Err(DataError::FieldCount {
                    file: file.into(),
                    line,
                    expected: t.header.len(),
                    found: record.len(),
                });
            }
            t.rows.push(record.iter().map(str::to_string).collect());
            t.lines.push(line);
        }
        Ok(t)
    }

    /// The index of column `name` (`hint` says what it should hold, for the error).
    pub fn column(&self, name: &str, hint: &str) -> Result<usize, DataError> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| DataError::MissingColumn {
                file: self.file.clone(),
                column: name.into(),
                hint: hint.into(),
            })
    }

    /// The trimmed text of row `row` in column `col` (a column that must exist).
    pub fn text(&self, row: usize, col: &str) -> &str {
        let k = self.header.iter().position(|h| h == col).expect("checked");
        self.rows[row][k].trim()
    }

    /// A value error at row `row`, column index `col`.
    pub fn bad(&self, row: usize, col: usize, reason: &str) -> DataError {
        DataError::Value {
            file: self.file.clone(),
            line: self.lines[row],
            column: self.header[col].clone(),
            value: self.rows[row][col].clone(),
            reason: reason.into(),
        }
    }
}

/// The 1-based line of the first non-blank byte at or after `offset`: the `csv` crate's own
/// line count does not count the blank lines it skips.
fn line_of(bytes: &[u8], offset: usize) -> usize {
    let offset = offset.min(bytes.len());
    let start = offset
        + bytes[offset..]
            .iter()
            .take_while(|&&b| b == b'\n' || b == b'\r')
            .count();
    1 + bytes[..start].iter().filter(|&&b| b == b'\n').count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields_blank_lines_and_line_numbers() {
        let t = Table::parse("t.csv", b"a, b\n1,\"x, \"\"y\"\"\"\n\n2,z\n", &["a", "b"]).unwrap();
        assert_eq!(t.header, ["a", "b"]);
        assert_eq!(t.rows, [vec!["1", "x, \"y\""], vec!["2", "z"]]);
        assert_eq!(t.lines, [2, 4]);
        assert_eq!(t.text(1, "b"), "z");
        assert_eq!(
            Table::parse("t.csv", b"a,b\n1,2,3\n", &[]).unwrap_err(),
            DataError::FieldCount {
                file: "t.csv".into(),
                line: 2,
                expected: 2,
                found: 3
            }
        );
        assert!(matches!(
            Table::parse("t.csv", b"a,b\n", &["c"]),
            Err(DataError::MissingColumn { .. })
        ));
        assert!(matches!(
            Table::parse("t.csv", b"", &[]),
            Err(DataError::File { .. })
        ));
    }
}
