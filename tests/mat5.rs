//! The MAT v5 reader on small files written by a tiny independent writer in this test
//! (little-endian, MATLAB's layout: tags, small elements, padding, miCOMPRESSED).
use mtc_tools::mat5::{parse, Class, Value};
use std::io::{Read, Write};

fn tag(ty: u32, data: &[u8]) -> Vec<u8> {
    let mut v = Vec::new();
    if data.len() <= 4 && ty != 14 {
        // small data element format
        v.extend_from_slice(&(ty | ((data.len() as u32) << 16)).to_le_bytes());
        let mut d = data.to_vec();
        d.resize(4, 0);
        v.extend_from_slice(&d);
        return v;
    }
    v.extend_from_slice(&ty.to_le_bytes());
    v.extend_from_slice(&(data.len() as u32).to_le_bytes());
    v.extend_from_slice(data);
    while v.len() % 8 != 0 {
        v.push(0);
    }
    v
}

fn i32s(x: &[i32]) -> Vec<u8> {
    x.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// miMATRIX with class, dims, name and the given body elements.
fn matrix(class: u32, flags: u32, dims: &[i32], name: &str, body: &[Vec<u8>]) -> Vec<u8> {
    let mut d = tag(6, &[(class | flags).to_le_bytes(), 0u32.to_le_bytes()].concat());
    d.extend(tag(5, &i32s(dims)));
    d.extend(tag(1, name.as_bytes()));
    for b in body {
        d.extend_from_slice(b);
    }
    tag(14, &d)
}

fn double(dims: &[i32], name: &str, x: &[f64]) -> Vec<u8> {
    matrix(6, 0, dims, name, &[tag(9, &x.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())])
}

fn file(vars: &[Vec<u8>]) -> Vec<u8> {
    let mut h = format!("{:<116}", "MATLAB 5.0 MAT-file, written by the mtc test").into_bytes();
    h.extend_from_slice(&[0; 8]);
    h.extend_from_slice(&0x0100u16.to_le_bytes());
    h.extend_from_slice(b"IM");
    for v in vars {
        h.extend_from_slice(v);
    }
    h
}

fn compressed(el: &[u8]) -> Vec<u8> {
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
    z.write_all(el).unwrap();
    let z = z.finish().unwrap();
    let mut v = 15u32.to_le_bytes().to_vec();
    v.extend_from_slice(&(z.len() as u32).to_le_bytes());
    v.extend(z); // no padding after compressed elements
    v
}

fn struct_1x1(name: &str, fields: &[(&str, Vec<u8>)]) -> Vec<u8> {
    let len = 32usize;
    let mut names = Vec::new();
    for (f, _) in fields {
        let mut b = f.as_bytes().to_vec();
        b.resize(len, 0);
        names.extend(b);
    }
    let mut body = vec![tag(5, &i32s(&[len as i32])), tag(1, &names)];
    body.extend(fields.iter().map(|(_, v)| v.clone()));
    matrix(2, 0, &[1, 1], name, &body)
}

#[test]
fn reads_doubles_column_major_with_small_name() {
    let f = file(&[double(&[2, 3], "a", &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0])]);
    let m = parse(&f).unwrap();
    let a = m.var("a").unwrap();
    let (dims, d) = a.numbers().unwrap();
    assert_eq!(dims, &[2, 3]);
    assert_eq!(d, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
}

#[test]
fn reads_compressed_struct_cell_and_stored_integer_types() {
    // velocity stored as int16 inside a double array (MATLAB does this for integer values)
    let vel = matrix(6, 0, &[2, 1], "", &[tag(3, &[(-1i16).to_le_bytes(), 0i16.to_le_bytes()].concat())]);
    let u8s = matrix(9, 0, &[1, 3], "", &[tag(2, &[7, 8, 9])]);
    let single = matrix(7, 0, &[1, 2], "", &[tag(7, &[1.5f32.to_le_bytes(), (-2.25f32).to_le_bytes()].concat())]);
    let logical = matrix(9, 0x0200, &[1, 2], "", &[tag(2, &[1, 0])]);
    let text = matrix(4, 0, &[1, 5], "", &[tag(4, &"hello".encode_utf16().flat_map(|c| c.to_le_bytes()).collect::<Vec<u8>>())]);
    let empty = tag(14, &[]);
    let cell = matrix(1, 0, &[2, 1], "", &[double(&[1, 1], "", &[42.0]), empty]);
    let s = struct_1x1("S", &[("velocity", vel), ("bytes", u8s), ("single", single), ("flag", logical), ("text", text), ("c", cell)]);
    let f = file(&[compressed(&s), double(&[1, 1], "after", &[3.5])]);
    let m = parse(&f).unwrap();
    let s = m.var("S").unwrap();
    assert_eq!(s.field("velocity").unwrap().vector(2).unwrap(), &[-1.0, 0.0]);
    assert_eq!(s.field("bytes").unwrap().vector(3).unwrap(), &[7.0, 8.0, 9.0]);
    assert_eq!(s.field("single").unwrap().vector(2).unwrap(), &[1.5, -2.25]);
    match s.field("flag").unwrap().v {
        Value::Numeric { class, data, .. } => assert_eq!((*class, data.as_slice()), (Class::Logical, &[1.0, 0.0][..])),
        other => panic!("{other:?}"),
    }
    match s.field("text").unwrap().v {
        Value::Char { text, .. } => assert_eq!(text, "hello"),
        other => panic!("{other:?}"),
    }
    let c = s.field("c").unwrap();
    assert_eq!(c.cell(0).unwrap().vector(1).unwrap(), &[42.0]);
    assert!(c.cell(1).unwrap().is_empty());
    // the variable after the (unpadded) compressed one
    assert_eq!(m.var("after").unwrap().vector(1).unwrap(), &[3.5]);
}

#[test]
fn navigation_errors_name_the_path() {
    let s = struct_1x1("S", &[("x", double(&[1, 2], "", &[1.0, f64::NAN]))]);
    let m = parse(&file(&[s])).unwrap();
    let e = m.var("S").unwrap().field("y").unwrap_err();
    assert!(e.starts_with("S: no field \"y\""), "{e}");
    let e = m.var("S").unwrap().field("x").unwrap().vector(2).unwrap_err();
    assert_eq!(e, "S.x: element 2 is NaN");
    let e = m.var("S").unwrap().field("x").unwrap().cell(0).unwrap_err();
    assert!(e.contains("S.x: expected a cell array, found double 1x2"), "{e}");
}

#[test]
fn truncated_empty_and_foreign_files_are_clear_errors() {
    let f = file(&[compressed(&double(&[3, 1], "v", &[1.0, 2.0, 3.0]))]);
    assert_eq!(parse(&[]).unwrap_err(), "empty file");
    assert!(parse(&f[..100]).unwrap_err().starts_with("truncated"));
    for cut in [130, 140, f.len() - 3] {
        let e = parse(&f[..cut]).unwrap_err();
        assert!(e.contains("truncated"), "cut {cut}: {e}");
    }
    let mut v73 = f.clone();
    v73[..10].copy_from_slice(b"MATLAB 7.3");
    assert!(parse(&v73).unwrap_err().contains("v7.3"));
    let mut junk = f.clone();
    junk[..6].copy_from_slice(b"HELLO!");
    assert!(parse(&junk).unwrap_err().contains("not a MATLAB 5.0 MAT-file"));
}

#[test]
fn unsupported_classes_open_but_refuse_data() {
    let sparse = matrix(5, 0, &[2, 2], "sp", &[]);
    let cplx = matrix(6, 0x0800, &[1, 1], "z", &[tag(9, &1.0f64.to_le_bytes()), tag(9, &2.0f64.to_le_bytes())]);
    let m = parse(&file(&[sparse, cplx, double(&[1, 1], "ok", &[1.0])])).unwrap();
    assert!(m.var("sp").unwrap().numbers().unwrap_err().contains("sparse (unsupported)"));
    assert!(m.var("z").unwrap().numbers().unwrap_err().contains("complex double"));
    assert_eq!(m.var("ok").unwrap().vector(1).unwrap(), &[1.0]);
}

#[test]
fn absurd_element_counts_are_refused_before_allocating() {
    let c = matrix(1, 0, &[1_000_000, 1_000_000], "c", &[]);
    let e = parse(&file(&[c])).unwrap_err();
    assert!(e.contains("truncated") && e.contains("elements claimed"), "{e}");
}

#[test]
fn reads_big_endian_files() {
    // hand-written big-endian: header "MI", one 1x2 double "b" = [1.5, -2]
    let be_tag = |ty: u32, d: &[u8]| {
        let mut v = ty.to_be_bytes().to_vec();
        v.extend_from_slice(&(d.len() as u32).to_be_bytes());
        v.extend_from_slice(d);
        while v.len() % 8 != 0 {
            v.push(0);
        }
        v
    };
    let mut body = be_tag(6, &[6u32.to_be_bytes(), 0u32.to_be_bytes()].concat());
    body.extend(be_tag(5, &[1i32.to_be_bytes(), 2i32.to_be_bytes()].concat()));
    body.extend(be_tag(1, b"b"));
    body.extend(be_tag(9, &[1.5f64.to_be_bytes(), (-2.0f64).to_be_bytes()].concat()));
    let mut f = format!("{:<116}", "MATLAB 5.0 MAT-file, big-endian test").into_bytes();
    f.extend_from_slice(&[0; 8]);
    f.extend_from_slice(&0x0100u16.to_be_bytes());
    f.extend_from_slice(b"MI");
    f.extend(be_tag(14, &body));
    let m = parse(&f).unwrap();
    assert_eq!(m.var("b").unwrap().vector(2).unwrap(), &[1.5, -2.0]);
}

/// A compressed element whose zlib stream is `z` (whatever it ends with).
fn compressed_raw(z: Vec<u8>) -> Vec<u8> {
    let mut v = 15u32.to_le_bytes().to_vec();
    v.extend_from_slice(&(z.len() as u32).to_le_bytes());
    v.extend(z);
    v
}

/// zlib header + deflate data flushed with a sync flush: no final block, no Adler-32.
fn zlib_without_end(el: &[u8]) -> Vec<u8> {
    let mut c = flate2::Compress::new(flate2::Compression::default(), true);
    let mut out = Vec::with_capacity(el.len() + 1024);
    c.compress_vec(el, &mut out, flate2::FlushCompress::Sync).unwrap();
    assert_eq!(c.total_in() as usize, el.len());
    out
}

fn zlib_complete(el: &[u8]) -> Vec<u8> {
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
    z.write_all(el).unwrap();
    z.finish().unwrap()
}

#[test]
fn zlib_streams_without_end_marker_or_checksum_are_read_when_complete() {
    let data: Vec<f64> = (0..500).map(|k| (k as f64 * 0.37).sin()).collect();
    let el = double(&[500, 1], "v", &data);
    let ok = |m: &mtc_tools::mat5::MatFile| assert_eq!(m.var("v").unwrap().vector(500).unwrap(), &data[..]);
    // complete stream: read, not counted
    let m = parse(&file(&[compressed_raw(zlib_complete(&el))])).unwrap();
    ok(&m);
    assert_eq!(m.unterminated_streams, 0);
    // no end marker, no checksum
    let no_end = zlib_without_end(&el);
    assert!(flate2::read::ZlibDecoder::new(&no_end[..]).read_to_end(&mut Vec::new()).is_err(), "stream should be incomplete");
    let m = parse(&file(&[compressed_raw(no_end.clone()), double(&[1, 1], "after", &[2.0])])).unwrap();
    ok(&m);
    assert_eq!(m.unterminated_streams, 1);
    assert_eq!(m.var("after").unwrap().vector(1).unwrap(), &[2.0]);
    // end marker but the checksum cut off
    let mut no_sum = zlib_complete(&el);
    no_sum.truncate(no_sum.len() - 4);
    let m = parse(&file(&[compressed_raw(no_sum)])).unwrap();
    ok(&m);
    assert_eq!(m.unterminated_streams, 1);
    // truly truncated: refused, saying how much arrived
    for keep in [no_end.len() / 2, no_end.len() - 40, 10] {
        let e = parse(&file(&[compressed_raw(no_end[..keep].to_vec())])).unwrap_err();
        assert!(e.contains("corrupt or truncated compressed element") && e.contains("ends early"), "{keep}: {e}");
        if keep > 10 {
            assert!(e.contains(&format!("of the {} bytes the element declares", el.len())), "{e}");
        }
    }
    // a wrong checksum is corruption, not a missing one
    let mut bad_sum = zlib_complete(&el);
    let n = bad_sum.len();
    bad_sum[n - 1] ^= 0x55;
    let e = parse(&file(&[compressed_raw(bad_sum)])).unwrap_err();
    assert!(e.contains("corrupt or truncated compressed element"), "{e}");
}

/// An opaque (classdef) object: flags, then name, type system, class name, then data.
fn opaque(name: &str, class: &str) -> Vec<u8> {
    let mut d = tag(6, &[17u32.to_le_bytes(), 0u32.to_le_bytes()].concat());
    d.extend(tag(1, name.as_bytes()));
    d.extend(tag(1, b"MCOS"));
    d.extend(tag(1, class.as_bytes()));
    d.extend(matrix(13, 0, &[2, 1], "", &[tag(6, &[0xdd00_0000u32.to_le_bytes(), 2u32.to_le_bytes()].concat())]));
    tag(14, &d)
}

#[test]
fn matlab_objects_open_with_their_class_and_refuse_data() {
    // old-style object (mxOBJECT_CLASS): dims, name, class name, then struct-like fields
    let fields = [
        tag(5, &i32s(&[32])),
        tag(1, &{
            let mut b = b"coeff".to_vec();
            b.resize(32, 0);
            b
        }),
    ];
    let mut body = vec![tag(1, b"cfit")];
    body.extend(fields);
    body.push(double(&[1, 2], "", &[1.0, 2.0]));
    let old = matrix(3, 0, &[1, 1], "", &body);
    let s = struct_1x1("S", &[("fit", old), ("model", opaque("", "table")), ("x", double(&[1, 1], "", &[1.0]))]);
    let m = parse(&file(&[compressed(&s), opaque("top", "cfit")])).unwrap();
    let e = m.var("S").unwrap().field("fit").unwrap().numbers().unwrap_err();
    assert!(e.starts_with("S.fit: contains MATLAB objects (class cfit), which only MATLAB can open"), "{e}");
    let e = m.var("S").unwrap().field("model").unwrap().field("a").unwrap_err();
    assert!(e.starts_with("S.model: contains MATLAB objects (class table)"), "{e}");
    assert_eq!(m.var("S").unwrap().field("x").unwrap().vector(1).unwrap(), &[1.0]);
    match m.var("top").unwrap().v {
        Value::Object { class, .. } => assert_eq!(class, "cfit"),
        other => panic!("{other:?}"),
    }
    let found = m.objects();
    assert_eq!(found, vec![("S.fit".to_string(), "cfit".to_string()), ("S.model".into(), "table".into()), ("top".into(), "cfit".into())]);
}

#[test]
fn paths_show_matlab_subscripts() {
    let s = |v: f64| struct_1x1("", &[("x", double(&[1, 1], "", &[v]))]);
    let c = matrix(1, 0, &[2, 2], "C", &[s(1.0), s(2.0), s(3.0), s(4.0)]);
    let m = parse(&file(&[c])).unwrap();
    let c = m.var("C").unwrap();
    let x = c.cell(2).unwrap().field("x").unwrap();
    assert_eq!((x.path.as_str(), x.vector(1).unwrap()), ("C{1,2}.x", &[3.0][..]));
    // a 2x1 struct array: field_at names the element
    let mut names = b"x".to_vec();
    names.resize(32, 0);
    let sa = matrix(2, 0, &[2, 1], "A", &[tag(5, &i32s(&[32])), tag(1, &names), double(&[1, 1], "", &[5.0]), double(&[1, 1], "", &[6.0])]);
    let m = parse(&file(&[sa])).unwrap();
    let a = m.var("A").unwrap();
    let n = a.field_at(1, "x").unwrap();
    assert_eq!((n.path.as_str(), n.scalar().unwrap()), ("A(2).x", 6.0));
    assert!(a.field_at(2, "x").unwrap_err().contains("element 3 out of range (has 2)"));
}
