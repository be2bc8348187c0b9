"""The asset bundle in public/models/: files per sex and a manifest with sha256 and size.

Only export (``run.export``) writes here. The manifest is the browser's only description of
what training produced; it is rebuilt from the files on disk after every export, so it can
never disagree with them.
"""
from __future__ import annotations

import hashlib
import json
import pathlib

MANIFEST = "manifest.json"
BUNDLE_VERSION = 1


def update_manifest(root: pathlib.Path) -> dict:
    """Lists every file under root/<sex>/ with its sha256 and size in bytes."""
    files = {}
    for path in sorted(root.glob("*/*")):
        if path.is_file():
            data = path.read_bytes()
            files[path.relative_to(root).as_posix()] = {
                "path": path.relative_to(root).as_posix(),
                "sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data)}
    manifest = {"version": BUNDLE_VERSION, "files": files}
    (root / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")
    return manifest
