"""Mesh and solid file formats (mm): binary STL, 3MF (write and read) and STEP AP214.

Writers are pure (arrays or solids in, bytes out) and deterministic: the same inputs and
library versions give byte-identical files (the STEP header time stamp and product names are
fixed, 3MF zip entries carry a fixed date).
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import tempfile
import zipfile
from collections.abc import Iterator
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from nailkit import __version__
from nailkit.errors import InputFileError, NailkitError

_FIXED_TIME = "1970-01-01T00:00:00"
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)


def stl_bytes(vertices: np.ndarray, faces: np.ndarray, name: str = "nailkit") -> bytes:
    """Binary STL (mm) of a triangle mesh (trimesh's writer); facet normals from the right-hand winding.

    The 80-byte header names the part and the unit, which trimesh leaves blank.
    """
    import trimesh

    mesh = trimesh.Trimesh(np.asarray(vertices, dtype=np.float64), np.asarray(faces), process=False)
    header = f"nailkit {name} binary STL, units mm".encode("ascii")[:80].ljust(80, b" ")
    return header + trimesh.exchange.stl.export_stl(mesh)[80:]


def threemf_bytes(vertices: np.ndarray, faces: np.ndarray, name: str, rotation: np.ndarray | None = None) -> bytes:
    """3MF package (mm) of one mesh; ``rotation`` (3x3) becomes the build-item transform.

    The transform also lifts the part onto the bed (lowest point at z = 0), so a slicer opens
    it in the print orientation. The zip carries fixed dates, so the bytes are deterministic.
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    rotation = np.eye(3) if rotation is None else np.asarray(rotation, dtype=np.float64)
    rotated = vertices @ rotation.T
    shift = -rotated.min(axis=0) * np.array([0.0, 0.0, 1.0])
    # 3MF matrices act on row vectors: p' = p M, so the 3x3 block is rotation^T.
    matrix = [*(rotation.T.reshape(-1)), *shift]
    verts = "".join(f'<vertex x="{x:.6f}" y="{y:.6f}" z="{z:.6f}"/>' for x, y, z in vertices)
    tris = "".join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>' for a, b, c in np.asarray(faces))
    model = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<model unit="millimeter" xml:lang="en-US" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">'
        f'<metadata name="Title">{name}</metadata><metadata name="Application">nailkit {__version__}</metadata>'
        f'<resources><object id="1" type="model" name="{name}"><mesh><vertices>{verts}</vertices>'
        f"<triangles>{tris}</triangles></mesh></object></resources>"
        f'<build><item objectid="1" transform="{" ".join(f"{v:.6f}" for v in matrix)}"/></build></model>'
    )
    content_types = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
        '<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
        '<Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>'
    )
    rels = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
        '<Relationship Target="/3D/3dmodel.model" Id="rel0" '
        'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>'
    )
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        for entry, text in (("[Content_Types].xml", content_types), ("_rels/.rels", rels), ("3D/3dmodel.model", model)):
            info = zipfile.ZipInfo(entry, date_time=_ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            archive.writestr(info, text.encode("utf-8"))
    return buffer.getvalue()


def read_3mf(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (mm, build transforms applied) and faces of every mesh object a 3MF file builds."""
    ns = {"m": "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"}
    try:
        with zipfile.ZipFile(path) as archive:
            model_name = next(n for n in archive.namelist() if n.lower().endswith(".model"))
            root = ElementTree.fromstring(archive.read(model_name))
    except (OSError, zipfile.BadZipFile, StopIteration, ElementTree.ParseError) as exc:
        raise InputFileError(f"{path}: not a readable 3MF file ({type(exc).__name__})") from None
    scale = {"millimeter": 1.0, "micron": 1e-3, "centimeter": 10.0, "meter": 1e3, "inch": 25.4, "foot": 304.8}
    unit = scale.get(root.get("unit", "millimeter"))
    if unit is None:
        raise InputFileError(f"{path}: unknown 3MF unit {root.get('unit')!r}")
    objects = {o.get("id"): o for o in root.iterfind("m:resources/m:object", ns)}
    all_v, all_f, offset = [], [], 0
    for item in root.iterfind("m:build/m:item", ns):
        obj = objects.get(item.get("objectid"))
        mesh = None if obj is None else obj.find("m:mesh", ns)
        if mesh is None:
            raise InputFileError(f"{path}: build item {item.get('objectid')!r} is not a mesh object")
        v = np.array([[float(e.get(k)) for k in "xyz"] for e in mesh.iterfind("m:vertices/m:vertex", ns)]).reshape(
            -1, 3
        )
        f = np.array(
            [[int(e.get(k)) for k in ("v1", "v2", "v3")] for e in mesh.iterfind("m:triangles/m:triangle", ns)]
        ).reshape(-1, 3)
        if item.get("transform"):
            m = np.array([float(x) for x in item.get("transform").split()]).reshape(4, 3)
            v = v @ m[:3] + m[3]
        all_v.append(v * unit)
        all_f.append(f + offset)
        offset += len(v)
    if not all_v or offset == 0:
        raise InputFileError(f"{path}: no mesh in the 3MF build")
    return np.vstack(all_v), np.vstack(all_f)


@contextlib.contextmanager
def _occt_setting(static, name: str, value: str) -> Iterator[None]:
    """Set OCCT's process-wide ``Interface_Static`` string ``name`` for the block, then restore it."""
    previous = static.CVal_s(name)
    static.SetCVal_s(name, value)
    try:
        yield
    finally:
        static.SetCVal_s(name, previous)


def step_bytes(solid, name: str) -> bytes:
    """STEP AP214 (mm) of a CadQuery solid, with a fixed header time stamp and product name.

    OCCT's process-wide ``write.step.unit`` is set to MM for the write and restored after it.
    Raises NailkitError if OCCT fails to translate or write the shape.
    """
    from OCP.APIHeaderSection import APIHeaderSection_MakeHeader
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.Interface import Interface_Static
    from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer
    from OCP.TCollection import TCollection_HAsciiString

    writer = STEPControl_Writer()  # defines the STEP settings; the unit is read at transfer and write
    with (
        _occt_setting(Interface_Static, "write.step.unit", "MM"),
        tempfile.TemporaryDirectory(prefix="nailkit-step-") as tmp,
    ):
        if writer.Transfer(solid.wrapped, STEPControl_AsIs) != IFSelect_RetDone:
            raise NailkitError(f"STEP export of {name}: OCCT could not translate the shape")
        header = APIHeaderSection_MakeHeader(writer.Model())
        header.SetName(TCollection_HAsciiString(name))
        header.SetTimeStamp(TCollection_HAsciiString(_FIXED_TIME))
        header.SetOriginatingSystem(TCollection_HAsciiString(f"nailkit {__version__}"))
        path = os.path.join(tmp, f"{name}.step")
        if writer.Write(path) != IFSelect_RetDone:
            raise NailkitError(f"STEP export of {name}: OCCT could not write the file")
        data = Path(path).read_bytes()
    # OCCT numbers its product names per process; make them the part name.
    return re.sub(rb"= PRODUCT\('[^']*',\s*'[^']*'", f"= PRODUCT('{name}','{name}'".encode(), data)
