//! A small reader for MATLAB level-5 MAT-files (`save -v7` and older, not the HDF5-based v7.3).
//!
//! Covers what gait libraries use: the 128-byte header (either byte order), data element tags
//! including the small-element format, `miCOMPRESSED` (zlib, also streams that some MATLAB
//! versions end without the end marker or checksum: [`inflate`]), `miMATRIX` with array flags,
//! dimensions and name, numeric classes (double, single, int8..uint64, logical; every stored
//! type is widened to `f64`), char arrays, cell arrays and struct arrays. MATLAB objects
//! (`mxOBJECT_CLASS`, old-style classes such as `cfit`; `mxOPAQUE_CLASS`, classdef objects) are
//! read as [`Value::Object`] with their class name; sparse, complex and function-handle arrays
//! as [`Value::Unsupported`]. A file holding one still opens; asking for its data gives a clear
//! error (for objects: "contains a MATLAB object (class cfit) ...").
//!
//! Data is column-major as in MATLAB: element `(i, j, k)` of a `d0 x d1 x d2` array is at
//! `i + d0 * (j + d1 * k)`. Navigation ([`Node`]) tracks a MATLAB-style path
//! (`GaitLibrary{1}.opt.params{3}.atime`, 1-based) for error messages.
mod inflate;
mod node;

pub use node::Node;

/// Array class of a numeric array (`mxDOUBLE_CLASS` ...), or logical.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    Double,
    Single,
    Int8,
    Uint8,
    Int16,
    Uint16,
    Int32,
    Uint32,
    Int64,
    Uint64,
    Logical,
}

/// One MATLAB array.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Numeric or logical array, column-major, widened to f64.
    Numeric { class: Class, dims: Vec<usize>, data: Vec<f64> },
    /// Char array (the characters in column-major order).
    Char { dims: Vec<usize>, text: String },
    /// Cell array, column-major.
    Cell { dims: Vec<usize>, items: Vec<Value> },
    /// Struct array: `items[element][field]`, elements column-major.
    Struct { dims: Vec<usize>, fields: Vec<String>, items: Vec<Vec<Value>> },
    /// A MATLAB object, which only MATLAB can decode: its class name (`cfit`, `table`...).
    /// Opaque (classdef) objects store no dimensions; they get `[1, 1]`.
    Object { class: String, dims: Vec<usize> },
    /// An array this reader does not decode (what it is, e.g. `sparse`, `complex double`).
    Unsupported { what: String, dims: Vec<usize> },
}

/// A MAT-file: its header text and top-level variables in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct MatFile {
    /// The 116-byte descriptive text (trimmed).
    pub header: String,
    /// `(name, value)` per top-level variable.
    pub vars: Vec<(String, Value)>,
    /// How many compressed elements ended without the zlib end marker or checksum (read
    /// because they inflated to exactly their declared size).
    pub unterminated_streams: usize,
}

const MI_INT8: u32 = 1;
const MI_UINT8: u32 = 2;
const MI_INT16: u32 = 3;
const MI_UINT16: u32 = 4;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_SINGLE: u32 = 7;
const MI_DOUBLE: u32 = 9;
const MI_INT64: u32 = 12;
const MI_UINT64: u32 = 13;
const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;
const MI_UTF8: u32 = 16;
const MI_UTF16: u32 = 17;
const MI_UTF32: u32 = 18;

/// `mxOPAQUE_CLASS`: classdef (MCOS) objects.
const MX_OPAQUE: u32 = 17;

/// Nesting limit (cells in structs in cells ...), against malicious files.
const MAX_DEPTH: usize = 64;

struct Reader<'a> {
    b: &'a [u8],
    pos: usize,
    be: bool,
}

impl<'a> Reader<'a> {
    fn u32_at(&self, at: usize) -> Result<u32, String> {
        let s = self.b.get(at..at + 4).ok_or_else(|| format!("truncated at byte {at}"))?;
        let a = [s[0], s[1], s[2], s[3]];
        Ok(if self.be { u32::from_be_bytes(a) } else { u32::from_le_bytes(a) })
    }

    /// Reads one data element tag and its payload; advances past padding (to 8 bytes),
    /// except after `miCOMPRESSED`, whose length is exact.
    fn element(&mut self) -> Result<(u32, &'a [u8]), String> {
        let start = self.pos;
        let first = self.u32_at(start)?;
        if first >> 16 != 0 {
            // small data element: type in the low 16 bits, size in the high 16, data in the next 4 bytes
            let (ty, n) = (first & 0xffff, (first >> 16) as usize);
            if n > 4 {
                return Err(format!("bad small data element at byte {start} (size {n} > 4)"));
            }
            let data = self.b.get(start + 4..start + 4 + n).ok_or_else(|| format!("truncated at byte {start}"))?;
            if self.b.len() < start + 8 {
                return Err(format!("truncated at byte {start}"));
            }
            self.pos = start + 8;
            return Ok((ty, data));
        }
        let n = self.u32_at(start + 4)? as usize;
        let end = start + 8 + n;
        let data = self.b.get(start + 8..end).ok_or_else(|| {
            format!("truncated: element at byte {start} needs {n} bytes, {} left", self.b.len().saturating_sub(start + 8))
        })?;
        self.pos = if first == MI_COMPRESSED { end } else { (end + 7) & !7 };
        if self.pos > self.b.len() {
            self.pos = self.b.len(); // final padding may be missing; harmless
        }
        Ok((first, data))
    }

    fn at_end(&self) -> bool {
        self.pos >= self.b.len()
    }
}

fn numbers(ty: u32, d: &[u8], be: bool) -> Result<Vec<f64>, String> {
    macro_rules! conv {
        ($t:ty, $n:expr) => {{
            if d.len() % $n != 0 {
                return Err(format!("data length {} is not a multiple of {}", d.len(), $n));
            }
            d.chunks_exact($n)
                .map(|c| {
                    let a: [u8; $n] = c.try_into().unwrap_or([0; $n]);
                    (if be { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) }) as f64
                })
                .collect()
        }};
    }
    Ok(match ty {
        MI_INT8 => d.iter().map(|&x| x as i8 as f64).collect(),
        MI_UINT8 | MI_UTF8 => d.iter().map(|&x| x as f64).collect(),
        MI_INT16 => conv!(i16, 2),
        MI_UINT16 | MI_UTF16 => conv!(u16, 2),
        MI_INT32 => conv!(i32, 4),
        MI_UINT32 | MI_UTF32 => conv!(u32, 4),
        MI_SINGLE => conv!(f32, 4),
        MI_DOUBLE => conv!(f64, 8),
        MI_INT64 => conv!(i64, 8),
        MI_UINT64 => conv!(u64, 8),
        _ => return Err(format!("unsupported numeric data type {ty}")),
    })
}

/// Parses a MAT-file from its bytes. Errors are one line, without the file name.
pub fn parse(b: &[u8]) -> Result<MatFile, String> {
    if b.is_empty() {
        return Err("empty file".into());
    }
    if b.len() < 128 {
        return Err(format!("truncated: {} bytes, a MAT-file header alone is 128", b.len()));
    }
    let header = String::from_utf8_lossy(&b[..116]).trim_end_matches([' ', '\0']).to_string();
    if header.starts_with("MATLAB 7.3") || b.get(512..516) == Some(b"\x89HDF") {
        return Err("MATLAB v7.3 (HDF5) MAT-files are not supported; re-save with save(..., '-v7')".into());
    }
    if !header.starts_with("MATLAB 5.0 MAT-file") {
        return Err("not a MATLAB 5.0 MAT-file (header does not start with \"MATLAB 5.0 MAT-file\")".into());
    }
    let be = match &b[126..128] {
        b"IM" => false,
        b"MI" => true,
        other => return Err(format!("bad endian indicator {other:?} in the header")),
    };
    let mut r = Reader { b, pos: 128, be };
    let mut vars = Vec::new();
    let mut unterminated_streams = 0;
    while !r.at_end() {
        let at = r.pos;
        let (ty, data) = r.element()?;
        let (name, v) = match ty {
            MI_COMPRESSED => {
                let z = inflate::inflate(data, be).map_err(|e| format!("variable at byte {at}: {e}"))?;
                unterminated_streams += usize::from(!z.complete);
                let raw = z.data;
                let mut inner = Reader { b: &raw, pos: 0, be };
                let (ty2, d2) = inner.element().map_err(|e| format!("variable at byte {at} (compressed): {e}"))?;
                if ty2 != MI_MATRIX {
                    return Err(format!("variable at byte {at}: compressed element holds type {ty2}, expected miMATRIX"));
                }
                matrix(d2, be, 0).map_err(|e| format!("variable at byte {at}: {e}"))?
            }
            MI_MATRIX => matrix(data, be, 0).map_err(|e| format!("variable at byte {at}: {e}"))?,
            _ => return Err(format!("unexpected top-level element type {ty} at byte {at}")),
        };
        vars.push((name, v));
    }
    Ok(MatFile { header, vars, unterminated_streams })
}

/// Decodes the payload of one `miMATRIX` element into (name, value).
fn matrix(d: &[u8], be: bool, depth: usize) -> Result<(String, Value), String> {
    if depth > MAX_DEPTH {
        return Err("arrays nested too deeply".into());
    }
    if d.is_empty() {
        // an empty miMATRIX: MATLAB writes [] in cells and struct fields like this
        return Ok((String::new(), Value::Numeric { class: Class::Double, dims: vec![0, 0], data: vec![] }));
    }
    let mut r = Reader { b: d, pos: 0, be };
    let (ty, flags) = r.element()?;
    if ty != MI_UINT32 || flags.len() < 8 {
        return Err("array flags missing".into());
    }
    let f0 = numbers(MI_UINT32, &flags[..4], be)?[0] as u32;
    let class = f0 & 0xff;
    if class == MX_OPAQUE {
        // no dimensions: name, type system (`MCOS`), class name, then the object's data
        let mut s = [String::new(), String::new(), String::new()];
        for (k, what) in ["name", "type system", "class name"].iter().enumerate() {
            let (ty, b) = r.element().map_err(|e| format!("MATLAB object: {what}: {e}"))?;
            if ty != MI_INT8 && ty != MI_UINT8 {
                return Err(format!("MATLAB object: {what} missing"));
            }
            s[k] = String::from_utf8_lossy(b).to_string();
        }
        let [name, _, class] = s;
        return Ok((name, Value::Object { class, dims: vec![1, 1] }));
    }
    let complex = f0 & 0x0800 != 0;
    let logical = f0 & 0x0200 != 0;
    let (ty, dd) = r.element()?;
    if ty != MI_INT32 {
        return Err("dimensions missing".into());
    }
    let dims: Vec<usize> = numbers(MI_INT32, dd, be)?.into_iter().map(|x| x.max(0.0) as usize).collect();
    let n = dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d)).ok_or("dimensions overflow")?;
    let (ty, nd) = r.element()?;
    if ty != MI_INT8 && ty != MI_UINT8 {
        return Err("array name missing".into());
    }
    let name = String::from_utf8_lossy(nd).to_string();
    let ctx = |e: String| if name.is_empty() { e } else { format!("{name}: {e}") };
    // every cell or struct element needs at least an 8-byte tag: refuse absurd claims before allocating
    if (class == 1 || class == 2) && n > d.len() / 8 {
        return Err(ctx(format!("truncated: {n} elements claimed in {} bytes", d.len())));
    }
    let v = match class {
        1 => {
            let mut items = Vec::with_capacity(n);
            for _ in 0..n {
                let (ty, cd) = r.element().map_err(ctx)?;
                if ty != MI_MATRIX {
                    return Err(ctx(format!("cell element of type {ty}, expected miMATRIX")));
                }
                items.push(matrix(cd, be, depth + 1).map_err(ctx)?.1);
            }
            Value::Cell { dims, items }
        }
        2 => {
            let (ty, ld) = r.element().map_err(ctx)?;
            let len = numbers(ty, ld, be).map_err(ctx)?.first().copied().unwrap_or(0.0) as usize;
            let (_, names) = r.element().map_err(ctx)?;
            if len == 0 || names.len() % len != 0 {
                return Err(ctx(format!("bad struct field names (length {len}, {} bytes)", names.len())));
            }
            let fields: Vec<String> = names.chunks(len).map(|c| String::from_utf8_lossy(c).trim_end_matches('\0').to_string()).collect();
            let mut items = Vec::with_capacity(n);
            for _ in 0..n {
                let mut row = Vec::with_capacity(fields.len());
                for f in &fields {
                    let (ty, fd) = r.element().map_err(|e| ctx(format!("field {f}: {e}")))?;
                    if ty != MI_MATRIX {
                        return Err(ctx(format!("field {f}: element of type {ty}, expected miMATRIX")));
                    }
                    row.push(matrix(fd, be, depth + 1).map_err(|e| ctx(format!("field {f}: {e}")))?.1);
                }
                items.push(row);
            }
            Value::Struct { dims, fields, items }
        }
        3 => {
            let (ty, cn) = r.element().map_err(|e| ctx(format!("MATLAB object: class name: {e}")))?;
            if ty != MI_INT8 && ty != MI_UINT8 {
                return Err(ctx("MATLAB object: class name missing".into()));
            }
            Value::Object { class: String::from_utf8_lossy(cn).to_string(), dims }
        }
        4 => {
            let (ty, cd) = if n == 0 && r.at_end() { (MI_UINT16, &[][..]) } else { r.element().map_err(ctx)? };
            let text = match ty {
                MI_UTF8 | MI_INT8 | MI_UINT8 => String::from_utf8_lossy(cd).to_string(),
                _ => numbers(ty, cd, be).map_err(ctx)?.into_iter().map(|c| char::from_u32(c as u32).unwrap_or('\u{fffd}')).collect(),
            };
            Value::Char { dims, text }
        }
        5 => Value::Unsupported { what: "sparse".into(), dims },
        6..=15 => {
            let cls = if logical {
                Class::Logical
            } else {
                [
                    Class::Double,
                    Class::Single,
                    Class::Int8,
                    Class::Uint8,
                    Class::Int16,
                    Class::Uint16,
                    Class::Int32,
                    Class::Uint32,
                    Class::Int64,
                    Class::Uint64,
                ][class as usize - 6]
            };
            if complex {
                Value::Unsupported { what: format!("complex {cls:?}").to_lowercase(), dims }
            } else {
                let (ty, pd) = if n == 0 && r.at_end() { (MI_DOUBLE, &[][..]) } else { r.element().map_err(ctx)? };
                let data = numbers(ty, pd, be).map_err(ctx)?;
                if data.len() != n {
                    return Err(ctx(format!("{} values for dimensions {dims:?}", data.len())));
                }
                Value::Numeric { class: cls, dims, data }
            }
        }
        16 => Value::Unsupported { what: "function handle".into(), dims },
        _ => Value::Unsupported { what: format!("array class {class}"), dims },
    };
    Ok((name, v))
}

impl Value {
    /// Dimensions of the array.
    pub fn dims(&self) -> &[usize] {
        match self {
            Value::Numeric { dims, .. }
            | Value::Char { dims, .. }
            | Value::Cell { dims, .. }
            | Value::Struct { dims, .. }
            | Value::Object { dims, .. }
            | Value::Unsupported { dims, .. } => dims,
        }
    }

    /// What this is, for messages: `double 60x1`, `cell 4x1`, `struct 1x1`.
    pub fn describe(&self) -> String {
        let d = self.dims().iter().map(|x| x.to_string()).collect::<Vec<_>>().join("x");
        let k = match self {
            Value::Numeric { class, .. } => format!("{class:?}").to_lowercase(),
            Value::Char { .. } => "char".into(),
            Value::Cell { .. } => "cell".into(),
            Value::Struct { .. } => "struct".into(),
            Value::Object { class, .. } => format!("MATLAB object of class {class}"),
            Value::Unsupported { what, .. } => format!("{what} (unsupported)"),
        };
        format!("{k} {d}")
    }
}

impl MatFile {
    /// The top-level variable `name`, as a navigable node.
    pub fn var(&self, name: &str) -> Option<Node<'_>> {
        self.vars.iter().find(|(n, _)| n == name).map(|(n, v)| Node { v, path: n.clone() })
    }

    /// Every MATLAB object in the file, at any depth: `(path, class)` in file order
    /// (MATLAB's unnamed `__function_workspace__` variable is not searched).
    pub fn objects(&self) -> Vec<(String, String)> {
        fn walk(v: &Value, path: String, out: &mut Vec<(String, String)>) {
            match v {
                Value::Object { class, .. } => out.push((path, class.clone())),
                Value::Cell { dims, items } => {
                    for (i, x) in items.iter().enumerate() {
                        walk(x, format!("{path}{{{}}}", node::subscript(dims, i)), out);
                    }
                }
                Value::Struct { dims, fields, items } => {
                    for (i, row) in items.iter().enumerate() {
                        let p = if items.len() == 1 { path.clone() } else { format!("{path}({})", node::subscript(dims, i)) };
                        for (f, x) in fields.iter().zip(row) {
                            walk(x, format!("{p}.{f}"), out);
                        }
                    }
                }
                _ => {}
            }
        }
        let mut out = Vec::new();
        for (n, v) in self.vars.iter().filter(|(n, _)| !n.is_empty()) {
            walk(v, n.clone(), &mut out);
        }
        out
    }
}

/// The refusal for MATLAB objects: `contains MATLAB objects (class cfit, table), which only ...`.
pub fn objects_message(classes: &[&str]) -> String {
    let mut seen: Vec<&str> = Vec::new();
    for &x in classes {
        if !seen.contains(&x) {
            seen.push(x);
        }
    }
    let hint = if seen.contains(&"cfit") { " (for a cfit: coeffvalues)" } else { "" };
    format!(
        "contains MATLAB objects (class {}), which only MATLAB can open: convert them to plain arrays in MATLAB{hint} \
         and save again with save(..., '-v7')",
        seen.join(", ")
    )
}
