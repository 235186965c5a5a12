//! A result table as a Python object: the Arrow PyCapsule interface (`__arrow_c_stream__`,
//! `__arrow_c_schema__`), through which polars, pyarrow, DuckDB and pandas read the batches
//! without a copy and without forage depending on any of them, and the raw columns that
//! `Table.to_pandas` (in Python) builds a pandas frame from with numpy alone.

use arrow_array::cast::AsArray;
use arrow_array::ffi_stream::FFI_ArrowArrayStream;
use arrow_array::types::{Float64Type, UInt32Type, UInt64Type};
use arrow_array::{Array, RecordBatch, RecordBatchIterator};
use arrow_schema::DataType;
use arrow_schema::ffi::FFI_ArrowSchema;
use pyo3::exceptions::{PyImportError, PyIndexError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyCapsule};

use forage::experiment::table::arrow;

/// What `Table.to_pandas` imports: the packages of the extra `pandas`.
const PANDAS: &[&str] = &["pandas", "numpy"];

/// One of a job's result tables (`timeseries` or `robots`): the columns of the CSV file of
/// that name, one Arrow record batch per run.
#[pyclass(module = "forage", frozen)]
pub struct Table {
    pub table: arrow::Table,
    pub name: &'static str,
}

#[pymethods]
impl Table {
    /// The Arrow C stream of the table's batches (the Arrow PyCapsule interface). A
    /// requested schema is not applied: the table is exported with its own types.
    #[pyo3(signature = (requested_schema = None))]
    fn __arrow_c_stream__<'py>(
        &self,
        py: Python<'py>,
        requested_schema: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyCapsule>> {
        let _ = requested_schema;
        let batches: Vec<Result<RecordBatch, arrow_schema::ArrowError>> =
            self.table.batches.iter().cloned().map(Ok).collect();
        let reader = RecordBatchIterator::new(batches, self.table.schema.clone());
        let stream = FFI_ArrowArrayStream::new(Box::new(reader));
        PyCapsule::new_with_value(py, stream, c"arrow_array_stream")
    }

    /// The Arrow C schema of the table (the Arrow PyCapsule interface).
    fn __arrow_c_schema__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyCapsule>> {
        let schema = FFI_ArrowSchema::try_from(self.table.schema.as_ref())
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        PyCapsule::new_with_value(py, schema, c"arrow_schema")
    }

    /// The column names, in the CSV file's order.
    #[getter]
    fn column_names(&self) -> Vec<String> {
        self.table.schema.fields().iter().map(|f| f.name().clone()).collect()
    }

    /// Each column's Arrow type: `utf8`, `uint32`, `uint64` or `float64`.
    #[getter]
    fn column_types(&self) -> Vec<&'static str> {
        self.table.schema.fields().iter().map(|f| type_name(f.data_type())).collect()
    }

    #[getter]
    fn num_rows(&self) -> usize {
        self.table.num_rows()
    }

    fn __len__(&self) -> usize {
        self.table.num_rows()
    }

    /// Column `index` in one piece: `(name, type, values)` where values are the
    /// little-endian bytes of a numeric column or a list of strings (None for null).
    fn _column<'py>(&self, py: Python<'py>, index: usize) -> PyResult<(String, &'static str, Bound<'py, PyAny>)> {
        let field = self.table.schema.fields().get(index).ok_or_else(|| PyIndexError::new_err(index))?;
        let columns = self.table.batches.iter().map(|b| b.column(index));
        let values: Bound<'py, PyAny> = match field.data_type() {
            DataType::Utf8 => {
                let mut out: Vec<Option<String>> = Vec::with_capacity(self.table.num_rows());
                for column in columns {
                    out.extend(column.as_string::<i32>().iter().map(|v| v.map(String::from)));
                }
                out.into_pyobject(py)?.into_any()
            }
            data_type => {
                let mut bytes: Vec<u8> = Vec::with_capacity(self.table.num_rows() * 8);
                for column in columns {
                    debug_assert_eq!(column.null_count(), 0, "numeric columns have no nulls");
                    match data_type {
                        DataType::UInt32 => column
                            .as_primitive::<UInt32Type>()
                            .values()
                            .iter()
                            .for_each(|v| bytes.extend(v.to_le_bytes())),
                        DataType::UInt64 => column
                            .as_primitive::<UInt64Type>()
                            .values()
                            .iter()
                            .for_each(|v| bytes.extend(v.to_le_bytes())),
                        _ => column
                            .as_primitive::<Float64Type>()
                            .values()
                            .iter()
                            .for_each(|v| bytes.extend(v.to_le_bytes())),
                    }
                }
                PyBytes::new(py, &bytes).into_any()
            }
        };
        Ok((field.name().clone(), type_name(field.data_type()), values))
    }

    /// The table as a polars DataFrame (`polars.DataFrame(table)`, without a copy). Needs
    /// polars (the extra `polars`).
    fn to_polars<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        import_for(slf.py(), "polars", "to_polars", "polars", &["polars"])?.call_method1("DataFrame", (slf,))
    }

    /// The table as a pandas DataFrame, built with numpy alone (no pyarrow): numeric
    /// columns keep their unsigned and float types, text columns are objects. Needs pandas
    /// and numpy (the extra `pandas`).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let numpy = import_for(py, "numpy", "to_pandas", "pandas", PANDAS)?;
        let pandas = import_for(py, "pandas", "to_pandas", "pandas", PANDAS)?;
        let columns = pyo3::types::PyDict::new(py);
        for index in 0..self.table.schema.fields().len() {
            let (name, type_name, values) = self._column(py, index)?;
            let column = match type_name {
                "utf8" => values,
                numeric => {
                    let dtype = match numeric {
                        "uint32" => "<u4",
                        "uint64" => "<u8",
                        _ => "<f8",
                    };
                    numpy.call_method1("frombuffer", (values, dtype))?
                }
            };
            columns.set_item(name, column)?;
        }
        pandas.call_method1("DataFrame", (columns,))
    }

    fn __repr__(&self) -> String {
        format!(
            "<forage.Table {}: {} rows × {} columns>",
            self.name,
            self.table.num_rows(),
            self.table.schema.fields().len()
        )
    }
}

/// `module` imported for `Table.{method}`, or an `ImportError` that names the packages the
/// method needs and the extra that installs them (forage itself depends on none of them), with
/// the import's own error as its cause.
fn import_for<'py>(
    py: Python<'py>,
    module: &str,
    method: &str,
    extra: &str,
    packages: &[&str],
) -> PyResult<Bound<'py, PyModule>> {
    py.import(module).map_err(|err| {
        if !err.is_instance_of::<PyImportError>(py) {
            return err;
        }
        let clear = PyImportError::new_err(format!(
            "Table.{method}() needs {}, which forage does not install by itself: install the extra \
             `{extra}` (`pip install './python[{extra}]'` in forage's repository) or `pip install {}`; \
             importing {module} failed: {}",
            packages.join(" and "),
            packages.join(" "),
            err.value(py)
        ));
        clear.set_cause(py, Some(err));
        clear
    })
}

fn type_name(data_type: &DataType) -> &'static str {
    match data_type {
        DataType::Utf8 => "utf8",
        DataType::UInt32 => "uint32",
        DataType::UInt64 => "uint64",
        _ => "float64",
    }
}
