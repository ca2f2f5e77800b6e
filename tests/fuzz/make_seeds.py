#!/usr/bin/env python3
"""Writes the hand-made seeds of tests/fuzz/corpus/<target>/ (committed; run again only to
change them). Each seed is a small valid input, or one a step from valid, that reaches a
different part of its parser. The glTF seeds add copies of the .gltf files under tests/data
whose external buffers and images are inlined as data URIs: the fuzz target reads no files.
Python's standard library only."""
import base64
import json
import pathlib
import struct
import zlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "fuzz" / "corpus"


def write(target, name, data):
    path = CORPUS / target / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data if isinstance(data, bytes) else data.encode())


def png(width, height, color_type, bit_depth, rows):
    """rows: the raw scanlines, without filter bytes."""
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(
            ">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    raw = b"".join(b"\0" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n" +
            chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def gray8(width, height):
    return png(width, height, 0, 8,
               [bytes((17 * x + 29 * y) & 255 for x in range(width)) for y in range(height)])


def npy(descr, shape, payload, version=1, fortran=False):
    header = "{'descr': '%s', 'fortran_order': %s, 'shape': (%s), }" % (
        descr, "True" if fortran else "False", ", ".join(str(s) for s in shape) +
        ("," if len(shape) == 1 else ""))
    lead = 10 if version == 1 else 12
    header += " " * ((-(lead + len(header) + 1)) % 64) + "\n"
    size = struct.pack("<H", len(header)) if version == 1 else struct.pack("<I", len(header))
    return b"\x93NUMPY" + bytes((version, 0)) + size + header.encode() + payload


# --- glTF ----------------------------------------------------------------------------------------

def data_uri(blob, media="application/octet-stream"):
    return "data:%s;base64,%s" % (media, base64.b64encode(blob).decode())


def inline(gltf_path):
    """The glTF with every external uri that names an existing file replaced by a data URI, or
    None when there is nothing to inline (or the file is not JSON)."""
    try:
        doc = json.loads(gltf_path.read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError):
        return None
    if not isinstance(doc, dict):
        return None
    changed = False
    for key in ("buffers", "images"):
        for item in doc.get(key, []) if isinstance(doc.get(key), list) else []:
            uri = item.get("uri") if isinstance(item, dict) else None
            if not isinstance(uri, str) or uri.startswith("data:") or ":" in uri:
                continue
            target = gltf_path.parent / uri
            if target.is_file():
                media = "image/png" if uri.endswith(".png") else (
                    "image/jpeg" if uri.endswith((".jpg", ".jpeg")) else "application/octet-stream")
                item["uri"] = data_uri(target.read_bytes(), media)
                changed = True
    return json.dumps(doc, separators=(",", ":")) if changed else None


def triangle_gltf(extra=None, with_texture=False):
    positions = struct.pack("<9f", 0, 0, -0.1, 0.01, 0, -0.1, 0, 0.01, -0.1)
    indices = struct.pack("<3H", 0, 1, 2) + b"\0\0"
    uvs = struct.pack("<6f", 0, 0, 1, 0, 0, 1)
    blob = positions + indices + uvs
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "tri"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 2},
                                    "indices": 1, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 0.5, 0.25, 1]}}],
        "buffers": [{"byteLength": len(blob), "uri": data_uri(blob)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                        {"buffer": 0, "byteOffset": 36, "byteLength": 6},
                        {"buffer": 0, "byteOffset": 44, "byteLength": 24}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, -0.1], "max": [0.01, 0.01, -0.1]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"}],
    }
    if with_texture:
        doc["images"] = [{"uri": data_uri(gray8(2, 2), "image/png")}]
        doc["textures"] = [{"source": 0, "sampler": 0}]
        doc["samplers"] = [{"magFilter": 9728, "wrapS": 33071, "wrapT": 33648}]
        doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
    if extra:
        extra(doc, blob)
    return doc


def glb(doc, blob):
    doc = json.loads(json.dumps(doc))
    doc["buffers"] = [{"byteLength": len(blob)}]
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    blob += b"\0" * (-len(blob) % 4)
    body = (struct.pack("<II", len(text), 0x4E4F534A) + text +
            struct.pack("<II", len(blob), 0x004E4942) + blob)
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def gltf_seeds():
    target = "gltf_import"
    doc = triangle_gltf()
    write(target, "triangle.gltf", json.dumps(doc, indent=1))
    write(target, "textured.gltf", json.dumps(triangle_gltf(with_texture=True), indent=1))
    blob = base64.b64decode(doc["buffers"][0]["uri"].split(",", 1)[1])
    write(target, "triangle.glb", glb(doc, blob))

    # A .glb whose image is a bufferView of the BIN chunk.
    image = gray8(2, 2)
    def image_view(d, b):
        d["bufferViews"].append({"buffer": 0, "byteOffset": len(b), "byteLength": len(image)})
        d["images"] = [{"bufferView": 3, "mimeType": "image/png"}]
        d["textures"] = [{"source": 0}]
        d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
    doc = triangle_gltf(image_view)
    write(target, "image_view.glb", glb(doc, blob + image))

    def lights_cameras(d, b):
        d["extensionsUsed"] = ["KHR_lights_punctual"]
        d["extensions"] = {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1, 1, 1], "intensity": 2, "range": 3},
            {"type": "directional"}, {"type": "spot", "spot": {}}]}}
        d["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.01}},
                        {"type": "orthographic", "orthographic":
                         {"xmag": 1, "ymag": 1, "znear": 0, "zfar": 1}}]
        d["nodes"] = [{"mesh": 0, "children": [1, 2]},
                      {"camera": 0, "translation": [0, 0, 1], "rotation": [0, 0, 0, 1]},
                      {"extensions": {"KHR_lights_punctual": {"light": 0}},
                       "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}]
    write(target, "lights_cameras.gltf", json.dumps(triangle_gltf(lights_cameras), indent=1))

    def strip_sparse(d, b):
        d["meshes"][0]["primitives"].append({"attributes": {"POSITION": 3}, "mode": 5})
        d["meshes"][0]["primitives"].append({"attributes": {"POSITION": 0}, "mode": 6})
        d["meshes"][0]["primitives"].append({"attributes": {"POSITION": 0}, "mode": 1})
        d["accessors"].append({"componentType": 5126, "count": 4, "type": "VEC3",
                               "sparse": {"count": 1,
                                          "indices": {"bufferView": 1, "componentType": 5123},
                                          "values": {"bufferView": 0}}})
    write(target, "modes_sparse.gltf", json.dumps(triangle_gltf(strip_sparse), indent=1))

    # Every .gltf under tests/data and samples/ with external files, inlined.
    for base in (ROOT / "tests" / "data", ROOT / "samples"):
        for path in sorted(base.rglob("*.gltf")):
            text = inline(path)
            if text is not None:
                name = "inlined-" + str(path.relative_to(base)).replace("/", "-")
                write(target, name, text)


# --- hologram inputs -----------------------------------------------------------------------------

def hologram_seeds():
    target = "hologram_input"
    sidecar = json.dumps({"wavelength_m": 6.33e-7, "pitch_m": 8e-6, "width": 3, "height": 2})
    c8 = struct.pack("<12f", *[0.5 * k - 1 for k in range(12)])
    write(target, "c8.bin", sidecar.encode() + b"\0" + npy("<c8", (2, 3), c8))
    c16 = struct.pack(">12d", *[0.25 * k for k in range(12)])
    write(target, "c16_big_v2.bin", sidecar.encode() + b"\0" + npy(">c16", (2, 3), c16, version=2))
    write(target, "c8_fortran_v3.bin",
          sidecar.encode() + b"\0" + npy("<c8", (2, 3), c8, version=3, fortran=True))
    bare = json.dumps({"wavelength_m": 5.32e-7, "pitch_m": 3.74e-6})
    write(target, "c8_1x1.bin", bare.encode() + b"\0" + npy("<c8", (1, 1), struct.pack("<2f", 1, 0)))
    write(target, "kinoform.bin", sidecar.encode() + b"\0" + gray8(3, 2))
    write(target, "kinoform_rgb.bin", bare.encode() + b"\0" +
          png(2, 2, 2, 8, [bytes(6), bytes(range(6))]))


# --- SLM profiles ----------------------------------------------------------------------------------

def profile_seeds():
    target = "slm_profile"
    usb = {
        "name": "fuzz-usb", "vendor": "v", "model": "m", "resolution": [1920, 1080],
        "pitch_m": 7.56e-6, "bit_depth": 1, "phase_levels": 16, "packing": "bitplane:4",
        "refresh_hz": 1440, "wavelength_range_m": [4e-7, 7e-7], "fill_factor": None,
        "phase_stroke_rad": 6.3, "phase_stroke_wavelength_m": 6.33e-7, "display": None,
        "usb": {"vendor_id": "0x0451", "product_id": "0xC900"}, "source": "hand-made seed"}
    write(target, "usb_bitplane.json", json.dumps(usb, indent=1))
    plm = dict(usb, name="fuzz-plm", packing="plm", phase_levels=4, plm={
        "displacement_ratios": [0, 0.3, 0.7, 1], "max_displacement_ratio": None,
        "memory_lut": [0, 1, 2, 3], "electrode_layout": [[0, 1]], "data_flip": [False, True]})
    write(target, "plm_small.json", json.dumps(plm, indent=1))
    plm8 = dict(plm, name="fuzz-plm-8-cells")
    plm8["plm"] = dict(plm["plm"], electrode_layout=[[0, 1, 2, 3], [4, 5, 6, 7]],
                       memory_lut=[0, 3, 12, 31])
    write(target, "plm_8_cells.json", json.dumps(plm8, indent=1))


# --- phase LUTs ------------------------------------------------------------------------------------

def lut_seeds():
    target = "phase_lut"
    write(target, "level.csv", "level\n0\n100\n200\n300\n")
    write(target, "phase_level.csv",
          "phase_rad,level\n0,0\n1.5707963267948966,60\n3.141592653589793,130\n"
          "4.71238898038469,190\n")
    write(target, "level_phase.csv", "level,phase_rad\r\n0, 0.1\r\n1, 2.5\r\n2, 4.0\r\n3, 7.5\r\n")
    write(target, "headerless.csv", "0,0\n1,10\n2,20\n")
    write(target, "meadowlark.lut", "# comment\n0 0\n1 7\n\n2\t15\n3 23\n")
    write(target, "single.txt", "; holoeye-style\n0\n12\n25\n")
    write(target, "levels.json", json.dumps({"levels": [0, 5, 9, 65535], "wavelength_m": 6.33e-7}))
    write(target, "response.json", json.dumps({"level_phase_rad": [0, 1, 2, 3, 4, 5, 6.5]}))


# --- correction maps ------------------------------------------------------------------------------

def correction_seeds():
    target = "correction_map"
    write(target, "gray8.bin", b"\0" + gray8(4, 3))
    write(target, "gray16.bin", b"\2" + png(3, 2, 0, 16, [struct.pack(">3H", 0, 30000, 65535),
                                                           struct.pack(">3H", 1, 2, 3)]))
    write(target, "rgb_gray.bin", b"\3" + png(2, 2, 2, 8, [bytes((7, 7, 7, 9, 9, 9))] * 2))
    write(target, "rgb_not_gray.bin", b"\0" + png(2, 1, 2, 8, [bytes((1, 2, 3, 4, 5, 6))]))
    write(target, "gray_alpha.bin", b"\1" + png(2, 1, 4, 8, [bytes((1, 255, 2, 255))]))
    write(target, "pgm.bin", b"\0P5\n3 2\n255\n" + bytes(range(6)))
    # An 8-bit palette BMP, 2x2, bottom-up rows padded to 4 bytes.
    palette = b"".join(bytes((g, g, g, 0)) for g in range(256))
    pixels = bytes((0, 64, 0, 0, 128, 255, 0, 0))
    offset = 14 + 40 + len(palette)
    bmp = (b"BM" + struct.pack("<IHHI", offset + len(pixels), 0, 0, offset) +
           struct.pack("<IiiHHIIiiII", 40, 2, 2, 1, 8, 0, len(pixels), 2835, 2835, 256, 0) +
           palette + pixels)
    write(target, "palette.bin", b"\0" + bmp)


# --- command-line values ---------------------------------------------------------------------------

def unit_seeds():
    target = "units"
    for k, text in enumerate(["8um", "635nm", "2.5e-3m", "-1.5mm", "0.01deg", "2mrad", "3\u00b5rad",
                              "45\u00b0", "1arcmin", "16ms", "2min", "1h", "1920x1080", "64X48",
                              "3,-4", "0.125,0.5deg", "0.1", "250mm", "bitplane:4", "rg16", "all",
                              "0,walk,2", "7", "1e308km", "8 um"]):
        write(target, "%02d.txt" % k, text)


# --- DLPC900 replies -----------------------------------------------------------------------------

def dlpc900_seeds():
    target = "dlpc900_reply"
    def report(flags, seq, data):
        body = bytes((flags, seq)) + struct.pack("<H", len(data)) + bytes(data)
        body += b"\0" * (-len(body) % 64)
        return body
    version = struct.pack("<4I", 0x06000000 | 3, 0x01020004, 0x00010000, 0x02000001)
    write(target, "firmware.bin", report(0xC0, 1, version))
    write(target, "status.bin", report(0xC0, 2, [0x11]))
    write(target, "error.bin", report(0xE0, 3, []))
    write(target, "long.bin", report(0xC0, 4, bytes(range(200))))
    write(target, "short.bin", report(0xC0, 5, bytes(70))[:64])


# --- ERLE -----------------------------------------------------------------------------------------

def erle_seeds():
    target = "erle"
    def size(w, h):
        return struct.pack("<HH", w - 1, h - 1)
    p, q = b"\x11\x22\x33", b"\x44\x55\x66"
    # 4x2: a repeat of 3 and a lone pixel; then a copy of 2 and two uncompressed pixels.
    stream = (b"\x03" + p + b"\x01" + q + b"\0\0" + b"\0\x01\x02" + b"\0\x02" + q + p + b"\0\0" +
              b"\0\x01\0")
    write(target, "repeat_copy.bin", size(4, 2) + stream)
    # The last line's end-of-line code left out, as TI's encoder writes.
    write(target, "no_eol.bin", size(2, 1) + b"\x02" + p + b"\0\x01\0")
    # A two-byte count: 200 repeats.
    write(target, "long_run.bin", size(200, 1) + b"\xc8\x01" + p + b"\0\0\0\x01\0")
    write(target, "pixels.bin", size(300, 3) + bytes(range(256)) * 2)
    write(target, "wide.bin", size(40000, 1) + p)


if __name__ == "__main__":
    gltf_seeds()
    hologram_seeds()
    profile_seeds()
    lut_seeds()
    correction_seeds()
    unit_seeds()
    dlpc900_seeds()
    erle_seeds()
