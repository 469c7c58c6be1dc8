//! Navigating a parsed MAT-file with MATLAB-style paths in every error:
//! `GaitLibrary{2}.opt.params{1}.atime`, `nested_lib{3,2}.right.aposition`, `lib(4).pposition`
//! (1-based, as MATLAB prints them; cells of more than one dimension get one subscript per
//! dimension).
use super::{objects_message, Value};

/// A value and its MATLAB-style path, for navigation with clear errors.
#[derive(Debug, Clone)]
pub struct Node<'a> {
    /// The value.
    pub v: &'a Value,
    /// Path from the top-level variable, e.g. `GaitLibrary{2}.opt.params{1}.atime`.
    pub path: String,
}

/// MATLAB subscripts (1-based, comma-separated) of column-major element `i` of an array of
/// `dims`: `3` for a vector, `3,2` for a matrix.
pub fn subscript(dims: &[usize], i: usize) -> String {
    let nontrivial = dims.iter().filter(|d| **d != 1).count();
    if dims.len() <= 2 && nontrivial <= 1 {
        return (i + 1).to_string();
    }
    let mut rem = i;
    let mut s = Vec::with_capacity(dims.len());
    for &d in dims {
        let d = d.max(1);
        s.push((rem % d + 1).to_string());
        rem /= d;
    }
    s.join(",")
}

impl<'a> Node<'a> {
    fn err(&self, msg: impl std::fmt::Display) -> String {
        format!("{}: {msg}", self.path)
    }

    /// "expected X, found Y"; for a MATLAB object, the object refusal instead.
    fn found(&self, expected: &str) -> String {
        match self.v {
            Value::Object { class, .. } => self.err(objects_message(&[class])),
            other => self.err(format!("expected {expected}, found {}", other.describe())),
        }
    }

    /// True when this is a struct with field `name`.
    pub fn has_field(&self, name: &str) -> bool {
        matches!(self.v, Value::Struct { fields, .. } if fields.iter().any(|f| f == name))
    }

    /// Field `name` of element 1 of a struct (a 1x1 struct, or the first of an array).
    pub fn field(&self, name: &str) -> Result<Node<'a>, String> {
        self.field_at(0, name)
    }

    /// Field `name` of element `i` (0-based, column-major) of a struct array; the path shows
    /// the element (`lib(4).pposition`) unless the struct is 1x1.
    pub fn field_at(&self, i: usize, name: &str) -> Result<Node<'a>, String> {
        match self.v {
            Value::Struct { fields, items, dims } => {
                let k = fields
                    .iter()
                    .position(|f| f == name)
                    .ok_or_else(|| self.err(format!("no field {name:?} (fields: {})", fields.join(", "))))?;
                let row = items.get(i).ok_or_else(|| {
                    if items.is_empty() {
                        self.err("empty struct array")
                    } else {
                        self.err(format!("element {} out of range (has {})", i + 1, items.len()))
                    }
                })?;
                let at = if items.len() == 1 { String::new() } else { format!("({})", subscript(dims, i)) };
                Ok(Node { v: &row[k], path: format!("{}{at}.{name}", self.path) })
            }
            _ => Err(self.found(&format!("a struct with field {name:?}"))),
        }
    }

    /// Cell element `i` (0-based here, shown 1-based in paths), column-major.
    pub fn cell(&self, i: usize) -> Result<Node<'a>, String> {
        match self.v {
            Value::Cell { items, dims } => items
                .get(i)
                .map(|v| Node { v, path: format!("{}{{{}}}", self.path, subscript(dims, i)) })
                .ok_or_else(|| self.err(format!("cell index {} out of range (has {})", i + 1, items.len()))),
            _ => Err(self.found("a cell array")),
        }
    }

    /// Number of elements (cells, struct elements, numbers).
    pub fn len(&self) -> usize {
        self.v.dims().iter().product()
    }

    /// True when the array has no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Numeric data (column-major) with its dimensions; rejects non-numeric and non-finite data.
    pub fn numbers(&self) -> Result<(&'a [usize], &'a [f64]), String> {
        match self.v {
            Value::Numeric { dims, data, .. } => {
                if let Some(k) = data.iter().position(|x| !x.is_finite()) {
                    return Err(self.err(format!("element {} is {}", k + 1, data[k])));
                }
                Ok((dims, data))
            }
            _ => Err(self.found("a numeric array")),
        }
    }

    /// Numeric data that must have exactly `n` elements (any shape).
    pub fn vector(&self, n: usize) -> Result<&'a [f64], String> {
        let (dims, d) = self.numbers()?;
        if d.len() != n {
            let ds = dims.iter().map(|x| x.to_string()).collect::<Vec<_>>().join("x");
            return Err(self.err(format!("expected {n} values, found {} ({ds})", d.len())));
        }
        Ok(d)
    }

    /// One finite number (a 1x1 numeric array).
    pub fn scalar(&self) -> Result<f64, String> {
        Ok(self.vector(1)?[0])
    }
}
