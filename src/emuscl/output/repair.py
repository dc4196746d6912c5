"""Repairing a torn run file, and the canonical rewrite that makes resumed runs bitwise equal.

``docs/output.md`` explains both: HDF5 writes the superblock last in a flush, so a kill
inside a write can leave a stale end-of-allocation address (EOA) and torn tail chunks;
and the byte layout of an HDF5 file depends on the history of its writes, so
:meth:`~emuscl.output.RunWriter.close` rewrites it in an order that depends only on the
content.
"""

from __future__ import annotations

import os
import struct
import tempfile
from collections.abc import Mapping

import h5netcdf
import h5py
import numpy as np

from ..errors import InputError, OutputError
from .dimensions import look_up_once, size_by_scale
from .io_errors import (
    IO_ERRORS, abandon, errno_of, handle_identity, io_failure, path_identity, replaced,
)
from .reader import check_exists, damaged_lengths, open_error
from .schema import HDF5_SIGNATURE, PROBE_PREFIX, ROOT_NAMES, is_complete

# The canonical rewrite copies at most this much of a variable at once.
COPY_BLOCK_BYTES = 64 * 2**20
# Free space the rewrite wants beyond the size of the file (the copy's metadata may
# differ in size from the original's).
REWRITE_SLACK_BYTES = 64 * 2**10

# Version-0 superblock (what h5netcdf writes with the default ``libver``; no checksum).
_SUPERBLOCK_HEAD_BYTES = 48
_SUPERBLOCK_VERSION_AT = 8
_OFFSET_SIZE_AT = 13
_OFFSET_SIZE = 8
_BASE_ADDRESS_AT = 24
_EOA_AT = 40
_ADDRESS = "<Q"


# --------------------------------------------------------------------------- canonical copy


def _copy_group(src, dst, limits: Mapping[str, int] | None = None) -> None:
    """Copy a netCDF group (dims, variables, attributes, subgroups) in canonical order.

    The schema goes through h5netcdf (so the copy is a proper netCDF-4 file); sizes and
    data go through the h5py datasets underneath (h5netcdf's ``shape`` is slow).
    ``limits`` caps the length of unlimited dimensions; incomplete groups are dropped.
    """
    look_up_once(src)
    dst_attrs = dst.attrs  # each ``.attrs`` looks the HDF5 object up again
    for k, v in src.attrs.items():
        dst_attrs[k] = v
    limits = dict(limits or {})
    # netCDF dimension ids give the original order (h5netcdf lists HDF5 creation order,
    # which moves a dimension behind the others once its coordinate variable exists)
    dims = sorted(src.dimensions.items(), key=lambda item: int(item[1]._dimid))
    sizes = {name: d.size for name, d in dims}
    unlimited = {name for name, d in dims if d.isunlimited()}
    for name, limit in limits.items():
        if name in unlimited:
            sizes[name] = min(sizes[name], int(limit))
    dst.dimensions = {name: (None if name in unlimited else sizes[name]) for name in sizes}
    size_by_scale(dst)
    pairs = []
    for name, var in src.variables.items():
        sds = var._h5ds
        attrs = dict(var.attrs)
        fill = attrs.pop("_FillValue", None)
        kwargs = {}
        if sds.chunks is not None:
            kwargs["chunks"] = sds.chunks
        if fill is not None:
            kwargs["fillvalue"] = fill
        dtype = h5py.string_dtype() if h5py.check_string_dtype(sds.dtype) else sds.dtype
        dvar = dst.create_variable(name, var.dimensions, dtype, **kwargs)
        dvar_attrs = dvar.attrs
        for k, v in attrs.items():
            dvar_attrs[k] = v
        shape = tuple(
            min(n, sizes[d]) if d in unlimited and d in limits else n
            for n, d in zip(sds.shape, var.dimensions, strict=True)
        )
        pairs.append((sds, dvar._h5ds, shape))
    dst_h5 = dst._h5group
    for name in unlimited:
        if name not in src.variables and sizes[name]:
            dst_h5[name].resize((sizes[name],))
    for sds, dds, shape in pairs:
        if dds.shape != shape:
            dds.resize(shape)
        if 0 in shape:
            continue
        if len(shape) == 0:
            dds[()] = sds[()]
            continue
        row = max(1, int(np.prod(shape[1:], dtype=np.int64)) * max(sds.dtype.itemsize, 1))
        block = max(1, COPY_BLOCK_BYTES // row)
        if sds.chunks is not None:  # whole chunks per block
            c0 = sds.chunks[0]
            block = max(c0, block // c0 * c0)
        for i in range(0, shape[0], block):
            j = min(i + block, shape[0])
            dds[i:j] = sds[i:j]
    for name in sorted(src.groups):
        group = src.groups[name]
        if not is_complete(group.attrs):
            continue  # torn by a kill while it was written: useless, dropped
        _copy_group(group, dst.create_group(name))


def canonical_rewrite(
    path: str, limits: Mapping[str, int] | None = None, *, identity: tuple | None = None
) -> None:
    """Rewrite ``path`` in canonical order: headers, then each variable's data, groups by name.

    The copy goes to a temporary file next to ``path`` (``.NAME.XXXXXXXX.tmp``) that is
    renamed over it, so the file stays valid throughout. ``limits`` as in the copy.
    ``identity`` -- the (device, inode) of the file a writer wrote -- makes sure the copy
    is of that file and replaces that file: if ``path`` holds another one, before or
    after the copy, nothing is replaced and :class:`OutputError` is raised. A failed
    write (an error with an errno), or too little free space for the copy, raises
    :class:`OutputError`; ``path`` then stays as it was.
    """
    directory = os.path.dirname(os.path.abspath(path))
    tmp = None
    try:
        if identity is not None and path_identity(path) != identity:
            raise replaced(path)
        _check_free_space(path, directory)
        fd, tmp = tempfile.mkstemp(
            prefix=f".{os.path.basename(path)}.", suffix=".tmp", dir=directory
        )
        os.close(fd)
        with h5netcdf.File(path, "r", locking=False) as src:
            if identity is not None and handle_identity(src._h5file) != identity:
                raise replaced(path)
            # no chunk cache: a failed write surfaces in the call that made it, not later
            # when a dataset is collected (where HDF5 cannot report it)
            dst = h5netcdf.File(tmp, "w", locking=False, rdcc_nbytes=0)
            try:
                _copy_group(src, dst, limits)
                dst.close()
            except BaseException:
                abandon(dst)
                raise
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, os.stat(path).st_mode & 0o7777)
        if identity is not None and path_identity(path) != identity:
            raise replaced(path)
        os.replace(tmp, path)
    except BaseException as exc:
        if tmp is not None:
            try:
                os.remove(tmp)
            except OSError:
                pass
        if isinstance(exc, IO_ERRORS) and errno_of(exc) is not None:  # not a damaged source
            raise io_failure(path, exc, "rewriting the file in canonical layout",
                             REWRITE_KEPT) from exc
        raise


REWRITE_KEPT = "the file keeps its frames, in the layout of its writes"


def _check_free_space(path: str, directory: str) -> None:
    """The copy is at most as large as the file: refuse to start one that cannot fit
    (a copy that fills the disk fails in HDF5 calls that cannot report it cleanly)."""
    try:
        st = os.statvfs(directory)
    except (OSError, AttributeError):
        return
    need = os.path.getsize(path) + REWRITE_SLACK_BYTES
    free = st.f_bavail * st.f_frsize
    if free < need:
        raise OutputError(f"{path}: I/O error while rewriting the file in canonical layout "
                          f"(ENOSPC: {need} bytes needed, {free} free); {REWRITE_KEPT}")


# --------------------------------------------------------------------------- salvage


def _superblock_eoa(fh) -> int | None:
    """End-of-allocation address of a version-0 superblock at offset 0 (else None)."""
    fh.seek(0)
    head = fh.read(_SUPERBLOCK_HEAD_BYTES)
    if (
        len(head) < _SUPERBLOCK_HEAD_BYTES
        or head[: len(HDF5_SIGNATURE)] != HDF5_SIGNATURE
        or head[_SUPERBLOCK_VERSION_AT] != 0
        or head[_OFFSET_SIZE_AT] != _OFFSET_SIZE
    ):
        return None
    base = struct.unpack_from(_ADDRESS, head, _BASE_ADDRESS_AT)[0]
    eoa = struct.unpack_from(_ADDRESS, head, _EOA_AT)[0]
    return eoa if base == 0 else None


def patch_eoa(path: str) -> bool:
    """Set a stale end-of-allocation address in the superblock to the file size.

    HDF5 writes the superblock last when it flushes, so a kill inside a flush leaves
    every other block of that flush on disk but the old EOA in the superblock; reads of
    the new blocks then fail with "addr overflow". A flush that *failed* (a full disk, a
    file size limit) can leave the opposite: the superblock, near the start of the file,
    written with the new EOA, the blocks past the end of the file missing; HDF5 then
    refuses the whole file ("truncated file"). With the EOA at the file size, every
    block that reached the disk is readable and the missing ones fail to read, as after
    a kill. Version-0 superblocks carry no checksum, so the fix is one 8-byte write in
    place (it needs no free space).
    """
    with open(path, "r+b") as fh:
        eoa = _superblock_eoa(fh)
        eof = os.fstat(fh.fileno()).st_size
        if eoa is None or eof == eoa:
            return False
        fh.seek(_EOA_AT)
        fh.write(struct.pack(_ADDRESS, eof))
        fh.flush()
        os.fsync(fh.fileno())
    return True


def repair_run(path) -> dict:
    """Repair a run file whose writer was killed inside a write (used by ``reopen``).

    Steps: (1) a stale superblock EOA is set to the file size; (2) root members whose
    object header cannot be read (a group being created) are unlinked; (3) if a
    dimension's tail is still not intact in every variable, or a group is marked
    incomplete, the file is rewritten (canonical layout) keeping only the intact rows and
    the complete groups. Never call it on a file a live writer still has open.

    Returns ``{"repaired": bool, "message": str, "eoa_patched": bool,
    "dropped_groups": [...], "trimmed": {dim: (length, kept)}}``.
    """
    path = os.fspath(path)
    check_exists(path)
    report = {
        "repaired": False,
        "message": "",
        "eoa_patched": False,
        "dropped_groups": [],
        "trimmed": {},
    }
    try:
        report["eoa_patched"] = patch_eoa(path)
        with h5py.File(path, "r+", locking=False) as h5:
            for name in list(h5):
                try:
                    obj = h5[name]
                except Exception:  # object header not on disk (a group being created)
                    if name in ROOT_NAMES or name.startswith(PROBE_PREFIX):
                        raise
                    del h5[name]
                    report["dropped_groups"].append(name)
                    continue
                if isinstance(obj, h5py.Group) and not is_complete(obj.attrs):
                    report["dropped_groups"].append(name)
            damage = damaged_lengths(h5)
        report["trimmed"] = damage
        if damage or report["dropped_groups"]:
            canonical_rewrite(path, limits={d: li[1] for d, li in damage.items()})
    except (InputError, OutputError):
        raise
    except Exception as exc:
        raise open_error(path, exc) from exc
    parts = []
    if report["eoa_patched"]:
        parts.append("end-of-file address restored")
    if report["dropped_groups"]:
        parts.append(f"dropped incomplete groups {report['dropped_groups']}")
    if damage:
        parts.append(
            "kept the intact rows ("
            + ", ".join(f"{d} {k} of {n}" for d, (n, k) in damage.items())
            + ")"
        )
    report["repaired"] = bool(parts)
    report["message"] = "the last write was interrupted; " + "; ".join(parts) if parts else "intact"
    return report
