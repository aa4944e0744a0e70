//! Building and reading the DataFrames that stages exchange: a column-by-column builder and
//! typed readers whose errors name the missing or mistyped column (as a [`StageError`]).

use super::stage::StageError;
use polars_core::prelude::*;

/// A `StageError::Failed` from any displayable error.
pub fn fail(e: impl std::fmt::Display) -> StageError {
    StageError::Failed(e.to_string())
}

/// Builds a DataFrame column by column, in order.
#[derive(Default)]
pub struct FrameBuilder {
    columns: Vec<Column>,
}

impl FrameBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }
    /// A Float64 column.
    pub fn f64(mut self, name: &str, v: Vec<f64>) -> Self {
        self.columns.push(Column::new(name.into(), v));
        self
    }
    /// A UInt64 column.
    pub fn u64(mut self, name: &str, v: Vec<u64>) -> Self {
        self.columns.push(Column::new(name.into(), v));
        self
    }
    /// A UInt32 column.
    pub fn u32(mut self, name: &str, v: Vec<u32>) -> Self {
        self.columns.push(Column::new(name.into(), v));
        self
    }
    /// A Boolean column.
    pub fn bool(mut self, name: &str, v: Vec<bool>) -> Self {
        self.columns.push(Column::new(name.into(), v));
        self
    }
    /// A String column.
    pub fn str(mut self, name: &str, v: Vec<String>) -> Self {
        self.columns.push(Column::new(name.into(), v));
        self
    }
    /// A column of one value per row of `rows`, `value(row)`.
    pub fn column_of<R, T>(mut self, name: &str, rows: &[R], value: impl Fn(&R) -> T) -> Self
    where
        Series: NamedFrom<Vec<T>, [T]>,
    {
        let v: Vec<T> = rows.iter().map(value).collect();
        self.columns.push(Column::new(name.into(), v));
        self
    }
    /// The frame.
    pub fn build(self) -> Result<DataFrame, StageError> {
        Ok(DataFrame::new_infer_height(self.columns)?)
    }
}

/// A Float64 column as values (nulls read as NaN).
pub fn f64s(df: &DataFrame, col: &str) -> Result<Vec<f64>, StageError> {
    Ok(df
        .column(col)?
        .f64()?
        .iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect())
}

/// A Boolean column as values (nulls read as false).
pub fn bools(df: &DataFrame, col: &str) -> Result<Vec<bool>, StageError> {
    Ok(df
        .column(col)?
        .bool()?
        .iter()
        .map(|v| v.unwrap_or(false))
        .collect())
}

/// A String column as values (nulls read as empty strings).
pub fn strs(df: &DataFrame, col: &str) -> Result<Vec<String>, StageError> {
    Ok(df
        .column(col)?
        .str()?
        .iter()
        .map(|s| s.unwrap_or("").to_string())
        .collect())
}

/// A UInt64 column as values (nulls read as 0).
pub fn u64s(df: &DataFrame, col: &str) -> Result<Vec<u64>, StageError> {
    Ok(df
        .column(col)?
        .u64()?
        .iter()
        .map(|v| v.unwrap_or(0))
        .collect())
}

/// Any numeric column cast to Float64, if it exists (nulls as NaN): for readers that tolerate
/// artefacts of other versions (`swimopt diff` across runs).
pub fn try_f64s(df: &DataFrame, col: &str) -> Option<Vec<f64>> {
    let c = df.column(col).ok()?.cast(&DataType::Float64).ok()?;
    Some(
        c.f64()
            .ok()?
            .iter()
            .map(|v| v.unwrap_or(f64::NAN))
            .collect(),
    )
}

/// [`bools`], `None` when the column is missing or not Boolean (see [`try_f64s`]).
pub fn try_bools(df: &DataFrame, col: &str) -> Option<Vec<bool>> {
    bools(df, col).ok()
}

/// [`strs`], `None` when the column is missing or not a String column (see [`try_f64s`]).
pub fn try_strs(df: &DataFrame, col: &str) -> Option<Vec<String>> {
    strs(df, col).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_read_back_with_nulls_defaulted_and_errors_naming_the_column() {
        let df = FrameBuilder::new()
            .f64("x", vec![1.0, 2.5])
            .u64("n", vec![3, 4])
            .bool("b", vec![true, false])
            .str("s", vec!["a".into(), "b".into()])
            .build()
            .unwrap();
        assert_eq!(f64s(&df, "x").unwrap(), [1.0, 2.5]);
        assert_eq!(u64s(&df, "n").unwrap(), [3, 4]);
        assert_eq!(bools(&df, "b").unwrap(), [true, false]);
        assert_eq!(strs(&df, "s").unwrap(), ["a", "b"]);
        assert_eq!(try_f64s(&df, "n").unwrap(), [3.0, 4.0]);
        assert!(try_f64s(&df, "missing").is_none());
        let e = f64s(&df, "missing").unwrap_err().to_string();
        assert!(e.contains("missing"), "{e}");
        let nulls =
            DataFrame::new_infer_height(vec![Column::new("x".into(), [Some(1.0), None])]).unwrap();
        assert!(f64s(&nulls, "x").unwrap()[1].is_nan());
    }
}
