"""Results as they are computed: XDMF time series for ParaView and a CSV of the quantities of interest.

Both are written after every accepted step (the CSV flushed and synced, the XDMF's HDF5 data and XML index
rewritten by DOLFINx on each write), so a crash loses at most the step in progress.
XDMF holds fields at the mesh's degree: P2 fields are interpolated to P1 (the mesh is linear), which is
what ParaView's XDMF reader expects.
"""
from __future__ import annotations

import csv
import os
from pathlib import Path

import basix.ufl
from dolfinx import fem, io


class FieldWriter:
    """One XDMF file per sub-domain (``fluid.xdmf``, ``solid.xdmf``) with the requested fields."""

    def __init__(self, directory: Path, domain_name: str, functions: list[fem.Function]):
        self.functions = functions
        msh = functions[0].function_space.mesh
        self.path = directory / f"{domain_name}.xdmf"
        self.file = io.XDMFFile(msh.comm, str(self.path), "w")
        self.file.write_mesh(msh)
        self._written = []
        for f in functions:
            if f.function_space.ufl_element().embedded_superdegree == 0:  # cell data (DG0): as it is
                self._written.append(f)
                continue
            shape = f.function_space.value_shape
            element = basix.ufl.element("Lagrange", msh.basix_cell(), 1, shape=shape if shape else None)
            self._written.append(fem.Function(fem.functionspace(msh, element), name=f.name))

    def write(self, t: float) -> None:
        for source, target in zip(self.functions, self._written):
            if target is not source:
                target.interpolate(source)
            self.file.write_function(target, t)

    def close(self) -> None:
        self.file.close()


class QuantityTable:
    """The per-step CSV (rank 0 writes; the others hold nothing)."""

    def __init__(self, path: Path, columns: list[str], comm):
        self.comm = comm
        self.columns = columns
        self._file = None
        if comm.rank == 0:
            self._file = open(path, "w", newline="")
            self._writer = csv.DictWriter(self._file, fieldnames=columns)
            self._writer.writeheader()
            self._file.flush()

    def append(self, row: dict) -> None:
        self.extend([row])

    def extend(self, rows: list[dict]) -> None:
        """Writes the rows, then flushes and syncs once."""
        if self._file is None:
            return
        for row in rows:
            self._writer.writerow({k: (f"{v:.16e}" if isinstance(v, float) else v) for k, v in row.items()})
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        if self._file is not None:
            self._file.close()


class ContactProfileWriter:
    """``contact_profile.csv``: the contact pressure and gap at every slave node (the P2 mid-edge nodes too)
    at each field output, ordered along the face, with the deformed position (ParaView: CSV reader, Table To
    Points on x, y). The XDMF contact_pressure is a field of the whole solid mesh at its vertices; this is the
    pressure on the contact line itself, the seed's Figure 3b."""

    COLUMNS = ["time", "slave", "position", "x", "y", "contact_pressure", "gap"]

    def __init__(self, path: Path, contact):
        self.contact = contact
        self.table = QuantityTable(path, self.COLUMNS, contact.comm)

    def write(self, t: float) -> None:
        rows = []
        for pair in self.contact.pairs:
            for position, x, y, pressure, gap, far in pair.face_profile():  # collective
                rows.append({"time": t, "slave": pair.slave_name, "position": position, "x": x, "y": y,
                             "contact_pressure": pressure, "gap": "" if far else gap})
        self.table.extend(rows)

    def close(self) -> None:
        self.table.close()
