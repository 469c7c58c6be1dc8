"""MAT v5 bytes by hand, for what scipy.io.savemat cannot write: compressed elements whose zlib
stream lacks its end marker or checksum (as some MATLAB versions write them), and classdef
(mxOPAQUE_CLASS) objects. Little-endian, MATLAB's element layout (tag: type u32, size u32,
data padded to 8 bytes; miCOMPRESSED not padded)."""
import struct
import zlib

MI_INT8, MI_UINT32, MI_INT32, MI_DOUBLE, MI_MATRIX, MI_COMPRESSED = 1, 6, 5, 9, 14, 15


def top_elements(b):
    """(type, payload) of each top-level element after the 128-byte header."""
    out, pos = [], 128
    while pos < len(b):
        ty, n = struct.unpack_from("<II", b, pos)
        out.append((ty, b[pos + 8:pos + 8 + n]))
        pos += 8 + n
        if ty != MI_COMPRESSED:
            pos = (pos + 7) & ~7
    return out


def recompress(b, how):
    """The file `b` (header + miCOMPRESSED elements, as savemat(do_compression=True) writes it)
    with each compressed element's zlib stream rewritten:
    - "no-end": deflate flushed with Z_SYNC_FLUSH, no final block, no Adler-32 checksum;
    - "no-checksum": the complete stream without its 4-byte checksum;
    - "cut": the "no-end" stream cut to 60% of its length (truly truncated data)."""
    out = bytearray(b[:128])
    for ty, payload in top_elements(b):
        assert ty == MI_COMPRESSED, "expected a compressed file"
        raw = zlib.decompress(payload)
        if how == "no-checksum":
            z = zlib.compress(raw)[:-4]
        else:
            c = zlib.compressobj()
            z = c.compress(raw) + c.flush(zlib.Z_SYNC_FLUSH)
            if how == "cut":
                z = z[: int(len(z) * 0.6)]
        out += struct.pack("<II", MI_COMPRESSED, len(z)) + z
    return bytes(out)


def tag(ty, data):
    t = struct.pack("<II", ty, len(data)) + data
    return t + b"\0" * (-len(t) % 8)


def _matrix(cls, dims, name, body):
    d = tag(MI_UINT32, struct.pack("<II", cls, 0)) + tag(MI_INT32, struct.pack("<%di" % len(dims), *dims))
    return tag(MI_MATRIX, d + tag(MI_INT8, name.encode()) + b"".join(body))


def double(name, values):
    return _matrix(6, [1, len(values)], name, [tag(MI_DOUBLE, struct.pack("<%dd" % len(values), *values))])


def struct1(name, fields):
    """A 1x1 struct of (field name, element) pairs."""
    names = b"".join(f.encode().ljust(32, b"\0") for f, _ in fields)
    body = [tag(MI_INT32, struct.pack("<i", 32)), tag(MI_INT8, names)] + [e for _, e in fields]
    return _matrix(2, [1, 1], name, body)


def cell(name, items):
    """A 1xN cell."""
    return _matrix(1, [1, len(items)], name, items)


def opaque(name, classname):
    """A classdef object (mxOPAQUE_CLASS = 17): flags, then no dimensions but three strings
    (name, type system MCOS, class name) and the object's data as a miMATRIX."""
    d = tag(MI_UINT32, struct.pack("<II", 17, 0))
    d += tag(MI_INT8, name.encode()) + tag(MI_INT8, b"MCOS") + tag(MI_INT8, classname.encode())
    d += _matrix(13, [6, 1], "", [tag(MI_UINT32, struct.pack("<6I", 0xDD000000, 2, 1, 1, 1, 1))])
    return tag(MI_MATRIX, d)


def file(elements):
    h = b"MATLAB 5.0 MAT-file, written by the mtc tests".ljust(116) + b"\0" * 8 + struct.pack("<H", 0x0100) + b"IM"
    return h + b"".join(elements)
