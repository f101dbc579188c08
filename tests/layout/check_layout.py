#!/usr/bin/env python3
"""The structs shared with the bindings have the C header's layout.

The Rust FFI (bindings/rust/splinecast-sys) and the ctypes test helper
(tests/python/splinecast_ctypes.py) mirror C structs by hand.  This reads
which structs and fields they mirror, generates a C program from the
public headers that prints sizeof and every field's offset and size,
generates a Rust program (a scratch crate on splinecast-sys) that prints
the same with size_of/offset_of!, reads ctypes' own offsets, and fails on
any difference, a field that one side lacks, or a size that differs
(a field appended in C and not mirrored).

    python3 tests/layout/check_layout.py BUILD_DIR SOURCE_DIR [--cargo CARGO] [--scenes]
"""
import argparse
import ctypes
import importlib.util
import os
import re
import shutil
import subprocess
import sys
import tempfile


def rust_structs(src):
    """{name: [field, ...]} of the #[repr(C)] structs with named fields."""
    text = open(os.path.join(src, "bindings/rust/splinecast-sys/src/lib.rs")).read()
    out = {}
    for m in re.finditer(r"#\[repr\(C\)\]\s*(?:#\[derive\([^)]*\)\]\s*)?pub struct (sc_\w+) \{(.*?)\n\s*\}",
                         text, re.S):
        fields = re.findall(r"^\s*pub (\w+):", m.group(2), re.M)
        if fields:  # opaque handles have only a private _p
            out[m.group(1)] = fields
    return out


def ctypes_structs(src):
    spec = importlib.util.spec_from_file_location(
        "sc_ctypes_layout", os.path.join(src, "tests/python/splinecast_ctypes.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = {}
    for v in vars(mod).values():
        if isinstance(v, type) and issubclass(v, ctypes.Structure) and hasattr(v, "_c_name"):
            out[v._c_name] = {"size": ctypes.sizeof(v),
                              "fields": {f[0]: (getattr(v, f[0]).offset, getattr(v, f[0]).size)
                                         for f in v._fields_}}
    return out


def c_layout(build, src, structs, scenes, work):
    """{name: {"size": n, "fields": {f: (offset, size)}}} from the headers."""
    inc = ["core", "store", "session", "image"] + (["scene"] if scenes else [])
    lines = ['#include <stddef.h>', '#include <stdio.h>', '#include "splinecast.h"',
             '#include "splinecast_store.h"', '#include "splinecast_session.h"',
             '#include "splinecast_image.h"']
    if scenes:
        lines.append('#include "splinecast_scene.h"')
    lines.append("int main(void) {")
    for name, fields in sorted(structs.items()):
        lines.append('printf("%s . %%zu 0\\n", sizeof(%s));' % (name, name))
        for f in fields:
            lines.append('printf("%s %s %%zu %%zu\\n", offsetof(%s, %s), sizeof(((%s *)0)->%s));'
                         % (name, f, name, f, name, f))
    lines.append("return 0; }")
    c = os.path.join(work, "layout.c")
    open(c, "w").write("\n".join(lines) + "\n")
    exe = os.path.join(work, "layout_c")
    cmd = ["cc", "-std=c99", c, "-o", exe] + ["-I" + os.path.join(src, d) for d in inc]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode:
        sys.exit("layout: the C probe does not compile (a mirrored field the header lacks?)\n"
                 + r.stderr)
    return parse(subprocess.run([exe], capture_output=True, text=True, check=True).stdout)


def rust_layout(src, build, structs, scenes, cargo, work):
    crate = os.path.join(work, "probe")
    os.makedirs(os.path.join(crate, "src"))
    feats = '", features = ["scenes"]' if scenes else '"'
    open(os.path.join(crate, "Cargo.toml"), "w").write(
        '[package]\nname = "layout-probe"\nversion = "0.0.0"\nedition = "2021"\n'
        '[dependencies]\nsplinecast-sys = { path = "%s%s }\n[workspace]\n'
        % (os.path.join(src, "bindings/rust/splinecast-sys"), feats))
    lock = os.path.join(src, "bindings/rust/Cargo.lock")
    if os.path.exists(lock):
        shutil.copy(lock, os.path.join(crate, "Cargo.lock"))
    body = ["use splinecast_sys as ffi;", "use std::mem::{offset_of, size_of};",
            "fn fsize<T, F>(_: fn(&T) -> &F) -> usize { size_of::<F>() }", "fn main() {"]
    for name, fields in sorted(structs.items()):
        body.append('println!("%s . {} 0", size_of::<ffi::%s>());' % (name, name))
        for f in fields:
            body.append('println!("%s %s {} {}", offset_of!(ffi::%s, %s), fsize(|s: &ffi::%s| &s.%s));'
                        % (name, f, name, f, name, f))
    body.append("}")
    open(os.path.join(crate, "src", "main.rs"), "w").write("\n".join(body) + "\n")
    env = dict(os.environ, SPLINECAST_LIB_DIR=os.path.join(build, "lib"),
               CARGO_TARGET_DIR=os.path.join(build, "layout-probe-target"))
    r = subprocess.run([cargo, "run", "--quiet", "--release"], cwd=crate, capture_output=True,
                       text=True, env=env)
    if r.returncode:
        sys.exit("layout: the Rust probe failed\n" + r.stderr[-4000:])
    return parse(r.stdout)


def parse(text):
    out = {}
    for line in text.split("\n"):
        if not line.strip():
            continue
        name, field, a, b = line.split()
        s = out.setdefault(name, {"size": None, "fields": {}})
        if field == ".":
            s["size"] = int(a)
        else:
            s["fields"][field] = (int(a), int(b))
    return out


def compare(side, mine, c):
    bad = []
    for name, s in sorted(mine.items()):
        if name not in c:
            bad.append("%s: %s is not in the C probe" % (side, name))
            continue
        if s["size"] != c[name]["size"]:
            bad.append("%s: sizeof(%s) = %s, the header's is %s (a field not mirrored?)"
                       % (side, name, s["size"], c[name]["size"]))
        for f, (off, sz) in s["fields"].items():
            co, cs = c[name]["fields"].get(f, (None, None))
            if (off, sz) != (co, cs):
                bad.append("%s: %s.%s at %s (%s bytes), the header's at %s (%s bytes)"
                           % (side, name, f, off, sz, co, cs))
    return bad


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("src")
    ap.add_argument("--cargo")
    ap.add_argument("--scenes", action="store_true")
    a = ap.parse_args()
    rs = rust_structs(a.src)
    if not a.scenes:
        rs.pop("sc_scene_edit", None)
    cs = ctypes_structs(a.src)
    names = dict(rs)
    for n, s in cs.items():
        names.setdefault(n, list(s["fields"]))
    with tempfile.TemporaryDirectory() as work:
        c = c_layout(a.build, a.src, names, a.scenes, work)
        bad = compare("ctypes", cs, c)
        checked = ["ctypes: %d structs" % len(cs)]
        if a.cargo:
            r = rust_layout(a.src, a.build, rs, a.scenes, a.cargo, work)
            for n in rs:
                if n not in r:
                    bad.append("rust: %s missing from the probe's output" % n)
            bad += compare("rust", r, c)
            checked.append("rust: %d structs" % len(rs))
    if bad:
        sys.exit("layout: the bindings do not match the header:\n  " + "\n  ".join(bad))
    print("layout: %s, every size and offset as in the header" % ", ".join(checked))


if __name__ == "__main__":
    main()
