"""Load libedmd through cffi: the ``ffi`` object (types) and ``lib`` (the shared library).

Why cffi's ABI mode (``ffi.cdef`` + ``ffi.dlopen``) rather than API mode:

* No compiler step beyond CMake. CMake already builds ``libedmd`` as a shared library and
  installs it into the package; API mode would compile a second, generated C extension that
  must match the interpreter, which is one more build product to keep in step.
* The library is the single source of truth. The declarations are read at import time from
  the very header that was installed next to the library (the text between the markers
  ``EDMD_CDEF_BEGIN`` and ``EDMD_CDEF_END`` in ``edmd.h``), so the Python layer cannot drift
  from the C API: there is no hand-copied cdef to forget to update.
* cffi releases the GIL around every call into a C function, in ABI mode as in API mode, so
  ``edmd_run`` lets other Python threads (and other gases in other threads) run meanwhile.
* The cost of ABI mode (a libffi call, a few hundred nanoseconds) is paid once per C call; the
  package never makes a C call per event, only per run, per chunk of a sampled run, and per
  array read (one call copies all N values), so the overhead is negligible.

Where the files are looked for (the first that exists wins):

* the library: ``$EDMD_LIBRARY``; else a file ``libedmd*.so*`` / ``libedmd*.dylib`` /
  ``edmd*.dll`` in this package's directory (where ``pip install .`` puts it); else in the
  installed distribution's directory (when this copy was imported from a source checkout);
  else the development builds ``<repo>/build/release/libedmd/``, ``<repo>/build/libedmd/``;
* the header: ``$EDMD_HEADER``; else ``edmd.h`` in this package's directory; else the source
  tree's ``<repo>/libedmd/include/edmd.h``.
"""

from __future__ import annotations

import glob
import os
import re

from cffi import FFI

__all__ = ["ffi", "lib", "library_path", "header_path", "cdef_source"]

_HERE = os.path.dirname(os.path.abspath(__file__))
_REPO = os.path.dirname(_HERE)

_BEGIN = "EDMD_CDEF_BEGIN"
_END = "EDMD_CDEF_END"

#: Size of the message buffers passed to the handle-less C functions.
MSG_SIZE = 512


def _installed_package_dir():
    """The directory of the installed pyedmd distribution, if any. When this module was
    imported from a source checkout (e.g. `python -m pyedmd` run at the repository root puts
    the checkout first on sys.path), the library is not next to it but in the installed copy
    that `pip install .` made from the same sources."""
    try:
        from importlib import metadata

        located = metadata.distribution("pyedmd").locate_file("pyedmd")
        path = os.path.abspath(str(located))
        return path if os.path.isdir(path) and path != _HERE else None
    except Exception:  # not installed, or metadata unreadable
        return None


def _search_dirs():
    yield _HERE
    installed = _installed_package_dir()
    if installed:
        yield installed
    for build in ("build/release/libedmd", "build/libedmd", "build"):
        yield os.path.join(_REPO, *build.split("/"))


def _library_candidates():
    patterns = ("libedmd*.so*", "libedmd*.dylib", "edmd*.dll")
    for directory in _search_dirs():
        found = []
        for pattern in patterns:
            found.extend(glob.glob(os.path.join(directory, pattern)))
        # Prefer the plain name (libedmd.so) over versioned names; all are the same library.
        for path in sorted(found, key=lambda p: (len(os.path.basename(p)), p)):
            if os.path.isfile(path):
                yield path


def _env_file(var):
    """The file named by the environment variable ``var`` (None if unset)."""
    env = os.environ.get(var)
    if env and not os.path.isfile(env):
        raise ImportError(f"{var}={env!r} does not name a file")
    return env or None


def _find_library() -> str:
    env = _env_file("EDMD_LIBRARY")
    if env:
        return env
    for path in _library_candidates():
        return path
    raise ImportError(
        "pyedmd: the shared library libedmd was not found in "
        f"{list(_search_dirs())!r} (install the package with `pip install .`, or build it "
        "with CMake); set EDMD_LIBRARY to its path"
    )


def _find_header() -> str:
    env = _env_file("EDMD_HEADER")
    if env:
        return env
    source_tree = os.path.join(_REPO, "libedmd", "include", "edmd.h")
    installed = _installed_package_dir()
    for path in (os.path.join(_HERE, "edmd.h"), source_tree,
                 os.path.join(installed, "edmd.h") if installed else ""):
        if os.path.isfile(path):
            return path
    raise ImportError(
        f"pyedmd: the header edmd.h was not found in {_HERE!r} nor in the source tree; "
        "set EDMD_HEADER to its path"
    )


_COMMENT = re.compile(r"/\*.*?\*/|//[^\n]*", re.S)


def cdef_source(header_text: str) -> str:
    """The declarations between the markers of ``edmd.h``, ready for ``ffi.cdef``.

    The markers may sit inside comments; the slice starts after the comment holding the begin
    marker and ends before the comment holding the end marker. Comments are removed (so a cut
    can never leave half a comment), preprocessor lines dropped and the token ``EDMD_API``
    removed.
    """
    begin = header_text.find(_BEGIN)
    if begin < 0:
        raise ImportError(f"edmd.h lacks the marker {_BEGIN}")
    # If the begin marker is inside a comment, start after that comment (which may itself
    # mention the end marker).
    opened = header_text.rfind("/*", 0, begin)
    closed = header_text.rfind("*/", 0, begin)
    if opened > closed:
        stop = header_text.find("*/", begin)
        begin = stop + 2 if stop >= 0 else begin + len(_BEGIN)
    else:
        begin += len(_BEGIN)
    end = header_text.find(_END, begin)
    if end < 0:
        raise ImportError(f"edmd.h lacks the marker {_END}")
    # If the end marker is inside a comment, end where that comment opens.
    opened = header_text.rfind("/*", begin, end)
    closed = header_text.rfind("*/", begin, end)
    if opened > closed:
        end = opened
    macros = _function_macros(_splice(_COMMENT.sub(" ", header_text)))
    body = _splice(_COMMENT.sub(" ", header_text[begin:end]))
    lines = [line for line in body.splitlines() if not line.lstrip().startswith("#")]
    return re.sub(r"\bEDMD_API\b", "", _expand("\n".join(lines), macros))


def _splice(text):
    """The lines continued by a backslash joined, as the preprocessor joins them first."""
    return re.sub(r"\\[ \t]*\n", " ", text)


_DEFINE = re.compile(r"^[ \t]*#[ \t]*define[ \t]+(\w+)\(([^)]*)\)(.*)$", re.M)


def _function_macros(text):
    """{name: (parameters, body)} of the function-like macros ``text`` defines."""
    return {m.group(1): ([p.strip() for p in m.group(2).split(",")], m.group(3).strip())
            for m in _DEFINE.finditer(text)}


def _arguments(text, start):
    """The comma-separated arguments of the call whose "(" is at ``start``, and the index
    after its ")"."""
    args, depth, piece = [], 0, start + 1
    for i in range(start, len(text)):
        if text[i] == "(":
            depth += 1
        elif text[i] == ")":
            depth -= 1
            if depth == 0:
                return [*args, text[piece:i].strip()], i + 1
        elif text[i] == "," and depth == 1:
            args.append(text[piece:i].strip())
            piece = i + 1
    raise ImportError(f"edmd.h: an unbalanced macro call at {text[start - 40:start + 1]!r}")


def _expand(text, macros):
    """``text`` with every call of ``macros`` replaced by its body, rescanned until none is
    left: the X-macro tables of edmd.h (such as EDMD_STATS_FIELDS, from which edmd_stats is
    declared) as the C preprocessor expands them, which cffi does not."""
    if not macros:
        return text
    call = re.compile(r"\b(" + "|".join(map(re.escape, macros)) + r")\s*\(")
    for _ in range(100):
        m = call.search(text)
        if not m:
            return text
        params, body = macros[m.group(1)]
        args, after = _arguments(text, m.end() - 1)
        if len(args) != len(params):
            raise ImportError(f"edmd.h: {m.group(1)} called with {len(args)} arguments, "
                              f"defined with {len(params)}")
        values = dict(zip(params, args))
        body = re.sub(r"\b\w+\b", lambda w: values.get(w.group(0), w.group(0)), body)
        text = text[:m.start()] + re.sub(r"\s*##\s*", "", body) + text[after:]
    raise ImportError("edmd.h: macro expansion does not end")


header_path = _find_header()
library_path = _find_library()

ffi = FFI()
with open(header_path, encoding="utf-8") as _f:
    ffi.cdef(cdef_source(_f.read()))
lib = ffi.dlopen(library_path)


def new_msg():
    """A fresh zeroed message buffer for a handle-less C function."""
    return ffi.new("char[]", MSG_SIZE)


def to_str(cstr) -> str:
    """A C string (``char *`` or ``char[]``) as a Python str; NULL gives ""."""
    if cstr == ffi.NULL:
        return ""
    return ffi.string(cstr).decode("utf-8", "replace")
