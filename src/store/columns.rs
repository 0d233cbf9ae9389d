//! Typed access to the columns of a record batch, tolerant of how other tools write them
//! (dictionary or plain, large or view strings, Int64 ids): the one column reader of the store.
//! A wrong type or a missing column is an error naming the column, never a panic.

use std::path::Path;

use super::error::{ensure_table as ensure, table_err, Result};
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int64Type, UInt32Type, UInt64Type};
use arrow_array::{Array, ArrayRef, BooleanArray, Float64Array, RecordBatch};
use arrow_schema::DataType;

/// A whole small table (a mission's), read into memory and read by column name.
pub struct Table {
    batches: Vec<RecordBatch>,
}

impl Table {
    pub fn read(path: &Path) -> Result<Self> {
        Ok(Self {
            batches: super::parquet::read_parquet(path)?,
        })
    }

    /// A Float64 column, nulls as `None`.
    pub fn f64s(&self, name: &str) -> Result<Vec<Option<f64>>> {
        let mut out = Vec::new();
        for b in &self.batches {
            let a = nullable_f64_column(b, name)?;
            out.extend((0..a.len()).map(|i| a.is_valid(i).then(|| a.value(i))));
        }
        Ok(out)
    }

    /// A non-null UInt64 (or non-negative Int64) column.
    pub fn u64s(&self, name: &str) -> Result<Vec<u64>> {
        let mut out = Vec::new();
        for b in &self.batches {
            out.extend(u64_values(column(b, name)?, name)?);
        }
        Ok(out)
    }

    /// A non-null string column.
    pub fn strings(&self, name: &str) -> Result<Vec<String>> {
        let mut out = Vec::new();
        for b in &self.batches {
            out.extend(map_strings(column(b, name)?, name, &mut |s| {
                Ok(s.to_string())
            })?);
        }
        Ok(out)
    }

    /// A Boolean column, nulls as `None`.
    pub(crate) fn opt_bools(&self, name: &str) -> Result<Vec<Option<bool>>> {
        let mut out = Vec::new();
        for b in &self.batches {
            let a = column(b, name)?;
            let a = a.as_boolean_opt().ok_or_else(|| {
                table_err!(
                    "column `{name}` has type {}, expected Boolean",
                    a.data_type()
                )
            })?;
            out.extend((0..a.len()).map(|i| a.is_valid(i).then(|| a.value(i))));
        }
        Ok(out)
    }

    /// A plain Utf8 column, nulls as `None`.
    pub(crate) fn opt_strings(&self, name: &str) -> Result<Vec<Option<String>>> {
        let mut out = Vec::new();
        for b in &self.batches {
            let a = column(b, name)?;
            let a = a.as_string_opt::<i32>().ok_or_else(|| {
                table_err!("column `{name}` has type {}, expected Utf8", a.data_type())
            })?;
            out.extend((0..a.len()).map(|i| a.is_valid(i).then(|| a.value(i).to_string())));
        }
        Ok(out)
    }

    /// The first value of a Float64 column (a summary table's one row), if any and not null.
    pub(crate) fn first_f64(&self, name: &str) -> Result<Option<f64>> {
        Ok(self.f64s(name)?.first().copied().flatten())
    }
}

/// Maps every value of a string column (a dictionary with any integer key, or plain, large or
/// view strings) through `f`, calling `f` once per distinct dictionary value.
pub(crate) fn map_strings<T: Clone>(
    array: &ArrayRef,
    name: &str,
    f: &mut impl FnMut(&str) -> Result<T>,
) -> Result<Vec<T>> {
    ensure!(array.null_count() == 0, "column `{name}` has nulls");
    match array.data_type() {
        DataType::Dictionary(_, _) => {
            let dict = array
                .as_any_dictionary_opt()
                .ok_or_else(|| table_err!("column `{name}`: unreadable dictionary"))?;
            let values = dict.values();
            if values.is_empty() {
                ensure!(array.is_empty(), "column `{name}`: empty dictionary");
                return Ok(Vec::new());
            }
            let mapped = map_strings(values, name, f)?;
            Ok(dict
                .normalized_keys()
                .iter()
                .map(|&k| mapped[k].clone())
                .collect())
        }
        DataType::Utf8 => {
            let s = array.as_string::<i32>();
            (0..s.len()).map(|i| f(s.value(i))).collect()
        }
        DataType::LargeUtf8 => {
            let s = array.as_string::<i64>();
            (0..s.len()).map(|i| f(s.value(i))).collect()
        }
        DataType::Utf8View => {
            let s = array.as_string_view();
            (0..s.len()).map(|i| f(s.value(i))).collect()
        }
        other => Err(table_err!(
            "column `{name}` has type {other}, expected strings"
        )),
    }
}

/// [`map_strings`] for a column with nulls (`None` where null).
pub(crate) fn map_nullable_strings<T: Clone>(
    array: &ArrayRef,
    name: &str,
    f: &mut impl FnMut(&str) -> Result<T>,
) -> Result<Vec<Option<T>>> {
    if array.null_count() == 0 {
        return Ok(map_strings(array, name, f)?.into_iter().map(Some).collect());
    }
    let mapped: Vec<Option<T>> = match array.data_type() {
        DataType::Dictionary(_, _) => {
            let dict = array
                .as_any_dictionary_opt()
                .ok_or_else(|| table_err!("column `{name}`: unreadable dictionary"))?;
            // Only the values valid rows point at are mapped: a dictionary read back from an
            // all-null column may hold placeholders.
            let names = map_strings(dict.values(), name, &mut |s| Ok(s.to_string()))?;
            let keys = dict.normalized_keys();
            let mut mapped: Vec<Option<T>> = vec![None; names.len()];
            let mut out = Vec::with_capacity(array.len());
            for (i, &k) in keys.iter().enumerate().take(array.len()) {
                if !array.is_valid(i) {
                    out.push(None);
                    continue;
                }
                let value = names
                    .get(k)
                    .ok_or_else(|| table_err!("column `{name}`: key {k} outside its dictionary"))?;
                if mapped[k].is_none() {
                    mapped[k] = Some(f(value)?);
                }
                out.push(mapped[k].clone());
            }
            out
        }
        DataType::Utf8 => {
            let s = array.as_string::<i32>();
            (0..s.len())
                .map(|i| s.is_valid(i).then(|| f(s.value(i))).transpose())
                .collect::<Result<_>>()?
        }
        other => {
            return Err(table_err!(
                "column `{name}` has type {other}, expected strings"
            ))
        }
    };
    Ok(mapped)
}

/// A nullable unsigned integer column (UInt32, UInt64 or non-negative Int64), as u64.
pub(crate) fn nullable_u64_values(a: &ArrayRef, name: &str) -> Result<Vec<Option<u64>>> {
    fn collect<T: arrow_array::ArrowPrimitiveType>(
        a: &arrow_array::PrimitiveArray<T>,
        name: &str,
        to: impl Fn(T::Native) -> Option<u64>,
    ) -> Result<Vec<Option<u64>>> {
        (0..a.len())
            .map(|i| {
                if a.is_null(i) {
                    return Ok(None);
                }
                to(a.value(i))
                    .map(Some)
                    .ok_or_else(|| table_err!("column `{name}` holds a negative value"))
            })
            .collect()
    }
    if let Some(a) = a.as_primitive_opt::<UInt32Type>() {
        return collect(a, name, |v| Some(u64::from(v)));
    }
    if let Some(a) = a.as_primitive_opt::<UInt64Type>() {
        return collect(a, name, Some);
    }
    if let Some(a) = a.as_primitive_opt::<Int64Type>() {
        return collect(a, name, |v| u64::try_from(v).ok());
    }
    // pandas turns an integer column with nulls into float64, NaN where null.
    if let Some(a) = a.as_primitive_opt::<Float64Type>() {
        return (0..a.len())
            .map(|i| {
                let v = a.value(i);
                if a.is_null(i) || v.is_nan() {
                    Ok(None)
                } else if v >= 0.0 && v.fract() == 0.0 && v < 2f64.powi(64) {
                    Ok(Some(v as u64))
                } else {
                    Err(table_err!("column `{name}` holds {v}, not a count"))
                }
            })
            .collect();
    }
    Err(table_err!(
        "column `{name}` has type {}, expected an unsigned integer",
        a.data_type()
    ))
}

/// Whether a column type holds the Null type anywhere (an all-null column as pandas writes
/// one: `null`, or a dictionary of `null`). The Parquet reader cannot decode such a column
/// (it panics), so the store never hands it one.
pub(crate) fn has_null_type(t: &DataType) -> bool {
    match t {
        DataType::Null => true,
        DataType::Dictionary(k, v) => has_null_type(k) || has_null_type(v),
        DataType::List(f) | DataType::LargeList(f) | DataType::FixedSizeList(f, _) => {
            has_null_type(f.data_type())
        }
        DataType::Struct(fields) => fields.iter().any(|f| has_null_type(f.data_type())),
        _ => false,
    }
}

pub(crate) fn column<'a>(batch: &'a RecordBatch, name: &str) -> Result<&'a ArrayRef> {
    batch
        .column_by_name(name)
        .ok_or_else(|| table_err!("no column `{name}`"))
}

/// A non-null Float64 column.
pub(crate) fn f64_column<'a>(batch: &'a RecordBatch, name: &str) -> Result<&'a Float64Array> {
    let a = nullable_f64_column(batch, name)?;
    ensure!(a.null_count() == 0, "column `{name}` has nulls");
    Ok(a)
}

pub(crate) fn nullable_f64_column<'a>(
    batch: &'a RecordBatch,
    name: &str,
) -> Result<&'a Float64Array> {
    let a = column(batch, name)?;
    a.as_any().downcast_ref::<Float64Array>().ok_or_else(|| {
        table_err!(
            "column `{name}` has type {}, expected Float64",
            a.data_type()
        )
    })
}

/// A non-null unsigned integer column (UInt64, or Int64 without negative values).
pub(crate) fn u64_values(a: &ArrayRef, name: &str) -> Result<Vec<u64>> {
    ensure!(a.null_count() == 0, "column `{name}` has nulls");
    if let Some(a) = a.as_primitive_opt::<UInt64Type>() {
        return Ok(a.values().to_vec());
    }
    if let Some(a) = a.as_primitive_opt::<UInt32Type>() {
        return Ok(a.values().iter().map(|&v| u64::from(v)).collect());
    }
    if let Some(a) = a.as_primitive_opt::<Int64Type>() {
        return a
            .values()
            .iter()
            .map(|&v| u64::try_from(v).map_err(|_| table_err!("column `{name}` holds {v}")))
            .collect();
    }
    Err(table_err!(
        "column `{name}` has type {}, expected UInt64",
        a.data_type()
    ))
}

pub(crate) fn bool_column<'a>(batch: &'a RecordBatch, name: &str) -> Result<&'a BooleanArray> {
    let a = column(batch, name)?;
    ensure!(a.null_count() == 0, "column `{name}` has nulls");
    a.as_boolean_opt().ok_or_else(|| {
        table_err!(
            "column `{name}` has type {}, expected Boolean",
            a.data_type()
        )
    })
}
