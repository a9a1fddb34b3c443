//! Measured data files: comma-separated tables with a header line, as the
//! commands `track` and `fit` read them. Errors name the file, the line and the
//! column, and say what was expected.
//!
//! Blank lines and lines starting with `#` are skipped; fields are trimmed. A
//! number may carry a `deg` or `rad` suffix (as on the command line).

use std::path::{Path, PathBuf};

/// One data file, read whole.
#[derive(Debug, Clone)]
pub struct Table {
    /// Where it came from (for messages).
    pub path: PathBuf,
    /// Column names.
    pub header: Vec<String>,
    /// The data rows with their line numbers (1-based, as an editor counts).
    pub rows: Vec<(usize, Vec<String>)>,
}

/// What is wrong with a data file, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}{}: {message}", path.display(), line.map_or(String::new(), |l| format!(":{l}")), column.as_ref().map_or(String::new(), |c| format!(", column {c}")))]
pub struct DataError {
    /// The file.
    pub path: PathBuf,
    /// The line (1-based), where one is to blame.
    pub line: Option<usize>,
    /// The column (`3 (x)`: 1-based position and name), where one is to blame.
    pub column: Option<String>,
    /// What was expected.
    pub message: String,
}

impl Table {
    /// Read `path`.
    pub fn read(path: &Path) -> Result<Table, DataError> {
        let text = std::fs::read_to_string(path).map_err(|e| DataError {
            path: path.into(),
            line: None,
            column: None,
            message: format!("cannot read the file: {e}"),
        })?;
        Table::parse(path, &text)
    }

    /// Parse the text of a data file (`path` only names it in messages).
    pub fn parse(path: &Path, text: &str) -> Result<Table, DataError> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .flexible(true)
            .from_reader(text.as_bytes());
        let err = |line: Option<usize>, message: String| DataError { path: path.into(), line, column: None, message };
        let mut header: Option<Vec<String>> = None;
        let mut rows = Vec::new();
        for rec in reader.records() {
            let rec = rec.map_err(|e| {
                let line = e.position().map(|p| p.line() as usize);
                err(line, format!("not a comma-separated line: {e}"))
            })?;
            let line = rec.position().map_or(0, |p| p.line() as usize);
            if rec.iter().all(|f| f.is_empty()) {
                continue;
            }
            let fields: Vec<String> = rec.iter().map(String::from).collect();
            match &header {
                None => {
                    for (i, name) in fields.iter().enumerate() {
                        if name.is_empty() {
                            return Err(DataError {
                                path: path.into(),
                                line: Some(line),
                                column: Some(format!("{}", i + 1)),
                                message: "empty column name in the header".into(),
                            });
                        }
                        if fields[..i].contains(name) {
                            return Err(DataError {
                                path: path.into(),
                                line: Some(line),
                                column: Some(format!("{} ({name})", i + 1)),
                                message: format!("column `{name}` appears twice in the header"),
                            });
                        }
                    }
                    header = Some(fields);
                }
                Some(h) => {
                    if fields.len() != h.len() {
                        return Err(err(
                            Some(line),
                            format!(
                                "{} fields, but the header has {} columns ({})",
                                fields.len(),
                                h.len(),
                                h.join(",")
                            ),
                        ));
                    }
                    rows.push((line, fields));
                }
            }
        }
        let header = header.ok_or_else(|| err(None, "empty file: expected a header line and data rows".into()))?;
        Ok(Table { path: path.into(), header, rows })
    }

    /// A table given as named columns of text fields (a caller's in-memory data,
    /// e.g. the Python package's dict or DataFrame), checked as a file's would be:
    /// non-empty, distinct names and columns of one length. Rows are numbered from 1,
    /// so messages read `NAME:ROW, column K (name): …`.
    pub fn from_columns(name: &str, columns: Vec<(String, Vec<String>)>) -> Result<Table, DataError> {
        let path = PathBuf::from(name);
        let err =
            |column: Option<String>, message: String| DataError { path: path.clone(), line: None, column, message };
        if columns.is_empty() {
            return Err(err(None, "no columns: expected named columns of data rows".into()));
        }
        let n = columns[0].1.len();
        for (i, (c, values)) in columns.iter().enumerate() {
            let at = Some(format!("{} ({c})", i + 1));
            if c.trim().is_empty() {
                return Err(err(Some(format!("{}", i + 1)), "empty column name".into()));
            }
            if columns[..i].iter().any(|(d, _)| d.trim() == c.trim()) {
                return Err(err(at, format!("column `{}` appears twice", c.trim())));
            }
            if values.len() != n {
                return Err(err(
                    at,
                    format!(
                        "{} values, but column 1 ({}) has {n}: the columns must be of one length",
                        values.len(),
                        columns[0].0
                    ),
                ));
            }
        }
        let header: Vec<String> = columns.iter().map(|(c, _)| c.trim().to_string()).collect();
        let rows = (0..n).map(|k| (k + 1, columns.iter().map(|(_, v)| v[k].trim().to_string()).collect())).collect();
        Ok(Table { path, header, rows })
    }

    /// The position of column `name`, or an error listing the columns there are.
    pub fn column(&self, name: &str) -> Result<usize, DataError> {
        self.header.iter().position(|h| h == name).ok_or_else(|| DataError {
            path: self.path.clone(),
            line: None,
            column: None,
            message: format!("no column `{name}` (the header has: {})", self.header.join(", ")),
        })
    }

    /// The error for row `row`, column `col`.
    pub fn error_at(&self, row: usize, col: usize, message: impl Into<String>) -> DataError {
        DataError {
            path: self.path.clone(),
            line: Some(self.rows[row].0),
            column: Some(format!("{} ({})", col + 1, self.header[col])),
            message: message.into(),
        }
    }

    /// The finite number in row `row`, column `col` (a `deg`/`rad` suffix allowed).
    pub fn number(&self, row: usize, col: usize) -> Result<f64, DataError> {
        let text = &self.rows[row].1[col];
        if text.is_empty() {
            return Err(self.error_at(row, col, "empty field: expected a number"));
        }
        crate::units::parse_value(text).map_err(|m| self.error_at(row, col, m))
    }

    /// Like [`Table::number`], but an empty field is `None`.
    pub fn optional_number(&self, row: usize, col: usize) -> Result<Option<f64>, DataError> {
        if self.rows[row].1[col].is_empty() {
            Ok(None)
        } else {
            self.number(row, col).map(Some)
        }
    }

    /// A whole column of finite numbers.
    pub fn numbers(&self, col: usize) -> Result<Vec<f64>, DataError> {
        (0..self.rows.len()).map(|r| self.number(r, col)).collect()
    }
}

impl Table {
    /// The gait schedule in the table: a column `t` (s; increasing, from 0) and
    /// one column per gait parameter to change, each row the values from its time
    /// on (an empty field leaves that parameter as it was). Every time and value is
    /// checked here, naming the line and column.
    pub fn schedule(&self, g: &crate::gait::GaitSpec) -> Result<Vec<crate::simulate::Change>, DataError> {
        let t_col = self.column("t")?;
        let mut params = Vec::new();
        for (c, name) in self.header.iter().enumerate() {
            if c == t_col {
                continue;
            }
            let Some(k) = g.index(name) else {
                return Err(DataError {
                    path: self.path.clone(),
                    line: None,
                    column: Some(format!("{} ({name})", c + 1)),
                    message: format!(
                        "not a parameter of the {} gait (a schedule changes gait parameters: {})",
                        g.name,
                        g.parameters.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
                    ),
                });
            };
            params.push((c, k));
        }
        if params.is_empty() {
            return Err(DataError {
                path: self.path.clone(),
                line: None,
                column: None,
                message: "a schedule needs a column `t` and at least one gait parameter's column".into(),
            });
        }
        let mut out: Vec<crate::simulate::Change> = Vec::with_capacity(self.rows.len());
        for r in 0..self.rows.len() {
            let t = self.number(r, t_col)?;
            if t < 0.0 {
                return Err(self.error_at(r, t_col, format!("the time {t} s is negative")));
            }
            if let Some(before) = out.last() {
                if t <= before.t {
                    return Err(self.error_at(
                        r,
                        t_col,
                        format!("the time {t} s does not come after the row before's {} s", before.t),
                    ));
                }
            }
            let mut set = Vec::new();
            for &(c, k) in &params {
                if let Some(x) = self.optional_number(r, c)? {
                    g.check(k, x).map_err(|e| self.error_at(r, c, e.to_string()))?;
                    set.push((k, x));
                }
            }
            out.push(crate::simulate::Change { t, set });
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cols(spec: &[(&str, &[&str])]) -> Vec<(String, Vec<String>)> {
        spec.iter().map(|(c, v)| (c.to_string(), v.iter().map(|s| s.to_string()).collect())).collect()
    }

    /// Columns in memory make the table a file with the same fields makes, rows
    /// numbered from 1; bad tables are refused naming the column.
    #[test]
    fn columns_make_the_table_a_file_makes() {
        let file = Table::parse(Path::new("t.csv"), "# c\ntheta_b,f,R\n10deg,1.5,-0.8\n20deg, 2 ,\n").unwrap();
        let mem = Table::from_columns(
            "data",
            cols(&[("theta_b", &["10deg", "20deg"]), ("f", &["1.5", " 2 "]), ("R", &["-0.8", ""])]),
        )
        .unwrap();
        assert_eq!(mem.header, file.header);
        let fields = |t: &Table| t.rows.iter().map(|r| r.1.clone()).collect::<Vec<_>>();
        assert_eq!(fields(&mem), fields(&file));
        assert_eq!(mem.rows.iter().map(|r| r.0).collect::<Vec<_>>(), [1, 2]);
        assert_eq!(mem.number(1, 1).unwrap(), 2.0);
        assert_eq!(mem.error_at(1, 2, "x").to_string(), "data:2, column 3 (R): x");
        let refused = |spec: &[(&str, &[&str])]| Table::from_columns("data", cols(spec)).unwrap_err().to_string();
        assert!(
            refused(&[("f", &["1"]), ("R", &["1", "2"])]).contains("column 2 (R): 2 values, but column 1 (f) has 1")
        );
        assert!(refused(&[("f", &["1"]), ("f", &["2"])]).contains("column 2 (f): column `f` appears twice"));
        assert!(refused(&[("f", &["1"]), (" f", &["2"])]).contains("column `f` appears twice"));
        assert!(refused(&[(" ", &["1"])]).contains("column 1: empty column name"));
        assert!(refused(&[]).contains("no columns"));
    }
}
