"""Frictionless contact between deformable solid boundaries: node-to-segment, one-pass, penalty or augmented
Lagrangian, consistent Newton Jacobian, any rank count.

For every (slave, master) pair of ``scene.contact``:

* Search (every residual and Jacobian evaluation, i.e. every Newton iteration): each slave node j (all local
  nodes, owned and ghost) is projected onto the DEFORMED master polyline, which is gathered onto every rank
  (small in 2D; the master may live on other ranks). Closest point xp_j = a + xi_j t on segment [a, b], t = b - a;
  master normal nn_j = continuous vertex-averaged normal interpolated at xi_j. Nodes farther than
  ``search_radius`` from the master, or projecting onto an end of the master polyline, are out of contact.
* The gap and the pressure are UFL expressions of the displacement u through the NODAL (P1) carriers xp, nn and
  the multiplier lam:  g = (X + u - xp) . nn,  p = max(0, lam - eps g)  (Cauchy pressure, per deformed length).
* Residual: the slave term  f_S = -int_S p nn . v |F t0| dS0  (UFL, in the solid residual; |F t0| is the
  stretch of the slave boundary, so the force is integrated over the deformed surface), and the exact
  reaction on the master  R_M = -N^T f_S  (N: slave node -> ends of its master segment, weights 1 - xi, xi),
  added to the assembled residual vector: the master receives exactly the opposite force.
* Jacobian, linearized: everything except lam, i.e. d f_S/du through u (UFL, assembled by DOLFINx) and through
  xp(u), nn(u) (C = df_S/dxp P + df_S/dnn Q, with P = dxp/du, Q = dnn/du built here: they couple a slave node to
  its master segment's end nodes and their neighbours, dofs that share no cell and may be on another rank), and
  d R_M/du = -N^T (d f_S/du + C) - (dN^T/dxi) f_S dxi/du. These entries are added to the assembled matrix.
  Lagged: the augmented-Lagrangian multiplier lam (Uzawa update between Newton solves), the active set of
  segments (the closest segment is re-chosen at every iteration, but its choice is not differentiated), and
  "far" nodes (out of search radius) carry a constant gap.
* Dirichlet dofs: rows and columns of Dirichlet dofs are left to DOLFINx (the extra entries are masked there),
  so a clamped master body is a rigid obstacle.
* A converged solve that leaves an element turned inside out (det F <= 0; St. Venant-Kirchhoff has zero energy
  for reflections, and a first full-load Newton step can push the slave several elements deep) is reported as
  not converged (DIVERGED_FUNCTION_DOMAIN), so the time loop splits the load step.
* P2 displacement: the slave points are all P2 nodes of the slave boundary, the master is the deformed
  polyline through the master's P2 nodes (each quadratic facet split at its midpoint node into two straight
  segments), and the slave term is integrated with nodal (3-point Gauss-Lobatto) quadrature, so the gap is
  evaluated exactly at the nodes (the P2 interpolant of the carriers overshoots between a node in contact and
  one out of range).
* Multi-field systems (FSI): with ``own_slave_term`` the slave term f_S and its derivative are assembled here
  on the solid mesh and added, with the master terms, to the solid block of the monolithic kind="mpi"
  system: ``attach`` maps the solid's global dof numbers to the system's (DOLFINx stacks each rank's owned
  dofs block after block; the map is gathered onto every rank).
* Limits: one-pass node-to-segment, so master nodes are not kept out of the slave (mesh the slave at least as
  finely as the master); frictionless; P1 or P2 (not P3); the master is a polyline, not the quadratic edge.

Penalty: eps = penalty * E_min / h, E_min the smaller Young's modulus of the two bodies, h the smallest
reference facet length of the slave boundary.
"""
from __future__ import annotations

import time

from mpi4py import MPI

import numpy as np
import ufl
from dolfinx import fem, la
import dolfinx.fem.petsc as fpetsc
from petsc4py import PETSc

from .schema import ConfigError
from .solver import SolveReport

_ROT = np.array([[0.0, 1.0], [-1.0, 0.0]])  # outward normal n = ROT t / |t| of a segment oriented along t
_I2 = np.eye(2)


def _body_of(domain, facets):
    """The cell adjacent to each of ``facets`` (exterior facets of the solid mesh: one cell each)."""
    msh = domain.mesh
    f2c = msh.topology.connectivity(1, 2)
    cells = np.array([f2c.links(f)[0] for f in facets], dtype=np.int32)
    return cells


class ContactPair:
    """One slave -> master pair on the solid's P1 displacement space."""

    def __init__(self, index, pair, config, solid, materials, prefix):
        self.config = config
        self.slave_name, self.master_name = pair.slave, pair.master
        self.prefix = prefix
        domain = solid.domain
        msh = domain.mesh
        self.comm = msh.comm
        V = solid.V
        self.V, self.u = V, solid.displacement
        self.bs = V.dofmap.index_map_bs
        imap = V.dofmap.index_map
        self.n_own = imap.size_local
        n_local = self.n_own + imap.num_ghosts
        self.l2g = imap.local_to_global(np.arange(n_local, dtype=np.int32))
        self.X = V.tabulate_dof_coordinates()[:, :2]
        self.rstart = imap.local_range[0] * self.bs
        self.nloc, self.nglob = self.n_own * self.bs, imap.size_global * self.bs

        self.slave = self._surface(domain, pair.slave, f"contact.pairs[{index}].slave")
        self.master = self._surface(domain, pair.master, f"contact.pairs[{index}].master")
        self._vertex_tables(self.master)

        # penalty eps = kappa * E_min / h_min(slave)
        E = {m.domain: m.youngs_modulus for m in materials}
        bodies = [self._body(domain, s, f"contact.pairs[{index}].{r}")
                  for s, r in ((self.slave, "slave"), (self.master, "master"))]
        self.E_min = min(E[b] for b in bodies)
        seg = self.slave["segs"]
        h_local = np.min(np.linalg.norm(self.X[seg[:, 1]] - self.X[seg[:, 0]], axis=1), initial=np.inf)
        self.h = self.comm.allreduce(float(h_local), op=MPI.MIN)
        self.eps = config.penalty * self.E_min / self.h
        self.g_far = 10.0 * config.search_radius  # gap given to nodes out of contact range

        # nodal carriers and the UFL slave term
        self.degree = V.ufl_element().embedded_superdegree
        Q1 = fem.functionspace(msh, ("Lagrange", self.degree))  # the nodal multiplier, on V's nodes
        self.xp = fem.Function(V, name=f"{prefix}_closest_point")
        self.nn = fem.Function(V, name=f"{prefix}_master_normal")
        self.lam = fem.Function(Q1, name=f"{prefix}_multiplier")
        if not np.array_equal(Q1.tabulate_dof_coordinates(), V.tabulate_dof_coordinates()):
            raise RuntimeError("contact: the scalar and vector spaces number their nodes differently")
        eps_c = fem.Constant(msh, PETSc.ScalarType(self.eps))
        u, v = self.u, ufl.TestFunction(V)
        X = ufl.SpatialCoordinate(msh)
        F = ufl.Identity(2) + ufl.grad(u)
        N0 = ufl.FacetNormal(msh)
        t0 = ufl.as_vector((-N0[1], N0[0]))
        self.stretch = ufl.sqrt(ufl.dot(F * t0, F * t0))
        self.gap = ufl.dot(X + u - self.xp, self.nn)
        self.pressure = ufl.max_value(0.0, self.lam - eps_c * self.gap)
        # P1: Gauss quadrature of the interpolated gap. P2: nodal quadrature (Gauss-Lobatto-Legendre, 3 points:
        # the facet's two end nodes and its midpoint node, weights 1/6, 4/6, 1/6 of the length), so the gap and
        # the pressure are evaluated exactly at the slave nodes: the P2 interpolant of the nodal carriers
        # overshoots (negative shape-function lobes) between a node in contact and one out of range, which
        # gave spurious pressures where every nodal gap was open
        metadata = ({"quadrature_degree": config.quadrature_degree} if self.degree == 1
                    else {"quadrature_rule": "GLL", "quadrature_degree": 3})
        self.ds = ufl.Measure("ds", domain=msh, subdomain_data=domain.facet_tags, metadata=metadata)
        dS = self.ds(domain.facet_ids[pair.slave])
        self.residual = -self.pressure * ufl.dot(self.nn, v) * self.stretch * dS
        du = ufl.TrialFunction(V)
        self._f_form = fem.form(self.residual)
        self._forms = {name: fem.form(ufl.derivative(self.residual, w, du))
                       for name, w in (("u", u), ("xp", self.xp), ("nn", self.nn))}
        self._mats = {name: fpetsc.create_matrix(f) for name, f in self._forms.items()}
        self._fS = fpetsc.create_vector(V)
        self._react = fpetsc.create_vector(V)
        self._force_forms = [fem.form(self.pressure * self.nn[i] * self.stretch * dS) for i in range(2)]
        # per slave facet (a DG0 cell function: each facet's one solid cell): its force and deformed length, with
        # the quadrature the force is integrated with; their ratio is the facet's mean pressure
        facet_cell = ufl.TestFunction(fem.functionspace(msh, ("DG", 0)))
        self._facet_forms = [fem.form(self.pressure * self.stretch * facet_cell * dS),
                             fem.form(self.stretch * facet_cell * dS)]
        self._n_cells_own = msh.topology.index_map(msh.topology.dim).size_local
        self._N = None
        self.state = None

    # -- static bookkeeping ----------------------------------------------------------------------------------
    def _surface(self, domain, name, path):
        msh = domain.mesh
        facets = domain.facet_tags.find(domain.facet_ids[name])
        f2c, c2f = msh.topology.connectivity(1, 2), msh.topology.connectivity(2, 1)
        n_fac_own = msh.topology.index_map(1).size_local
        dofmap = self.V.dofmap
        segs = []
        interior = int(any(len(f2c.links(f)) != 1 for f in facets[facets < n_fac_own]))
        if self.comm.allreduce(interior, op=MPI.MAX):  # collective: every rank raises
            raise ConfigError(path, f"{name!r} is not on the boundary of the solid (a facet has two solid cells): "
                              "a contact surface must be an exterior boundary")
        for f in facets[facets < n_fac_own]:
            cell = f2c.links(f)[0]
            local = int(np.flatnonzero(c2f.links(cell) == f)[0])
            cd = dofmap.cell_dofs(cell)
            closure = dofmap.dof_layout.entity_closure_dofs(1, local)
            a, b = cd[closure[0]], cd[closure[1]]
            on_facet = set(cd[closure])
            inner = [d for d in cd if d not in on_facet][0]
            t = self.X[b] - self.X[a]
            if np.dot(_ROT @ t, self.X[inner] - self.X[a]) > 0:  # ROT t must point out of the body
                a, b = b, a
            if len(closure) == 2:
                segs.append((a, b))
            elif len(closure) == 3:  # P2: the facet's midpoint node splits it into two straight segments
                m = cd[closure[2]]
                segs += [(a, m), (m, b)]
            else:
                raise ConfigError(path, f"contact supports displacement degree 1 or 2 (a facet has {len(closure)} "
                                  "nodes)")
        segs = np.array(segs, dtype=np.int32).reshape(-1, 2)
        if self.comm.allreduce(len(segs), op=MPI.SUM) == 0:
            raise ConfigError(path, f"the mesh has no facets tagged {name!r}")
        nodes = fem.locate_dofs_topological(self.V, 1, facets)
        gseg = np.concatenate(self.comm.allgather(self.l2g[segs].ravel())).reshape(-1, 2)
        return {"name": name, "facets": facets, "segs": segs, "nodes": nodes, "gseg": gseg}

    def _body(self, domain, surface, path):
        cells = _body_of(domain, surface["facets"][surface["facets"] < domain.mesh.topology.index_map(1).size_local])
        local = {name for name, tag in domain.cell_ids.items() if np.any(np.isin(cells, domain.cell_tags.find(tag)))}
        found = set().union(*self.comm.allgather(local))
        if len(found) != 1:
            raise ConfigError(path, f"{surface['name']!r} must bound exactly one solid body; it bounds {sorted(found)}")
        return found.pop()

    @staticmethod
    def _vertex_tables(surface):
        """Compact vertex numbering of the gathered polyline, vertex -> adjacent segments, polyline ends."""
        gv, inv = np.unique(surface["gseg"], return_inverse=True)
        vinv = inv.reshape(-1, 2)
        count = np.bincount(vinv.ravel(), minlength=len(gv))
        vseg = [[] for _ in gv]
        for e, (va, vb) in enumerate(vinv):
            vseg[va].append(e)
            vseg[vb].append(e)
        surface.update(vinv=vinv, nvert=len(gv), vseg=vseg, end_vertex=count == 1)

    # -- search: every Newton iteration ----------------------------------------------------------------------
    def prepare(self):
        bs, m = self.bs, self.master
        xdef = self.X + self.u.x.array.reshape(-1, bs)
        segx = np.concatenate(self.comm.allgather(xdef[m["segs"]].reshape(-1, 4))).reshape(-1, 2, 2)
        A, B = segx[:, 0], segx[:, 1]
        T = B - A
        L2 = np.einsum("ij,ij->i", T, T)
        nseg = (T @ _ROT.T) / np.sqrt(L2)[:, None]
        nv = np.zeros((m["nvert"], 2))
        np.add.at(nv, m["vinv"][:, 0], nseg)
        np.add.at(nv, m["vinv"][:, 1], nseg)
        snorm = np.linalg.norm(nv, axis=1)
        nv /= snorm[:, None]

        nodes = self.slave["nodes"]
        xs = xdef[nodes]
        sid, xi = np.zeros(len(nodes), dtype=np.int64), np.zeros(len(nodes))
        dist = np.full(len(nodes), np.inf)
        for start in range(0, len(nodes), max(1, 2_000_000 // max(1, len(A)))):  # brute force, in chunks
            sl = slice(start, start + max(1, 2_000_000 // max(1, len(A))))
            r = xs[sl, None, :] - A[None, :, :]
            x_ = np.clip(np.einsum("nkj,kj->nk", r, T) / L2[None, :], 0.0, 1.0)
            d = np.linalg.norm(r - x_[..., None] * T[None], axis=2)
            k = np.argmin(d, axis=1)
            rows = np.arange(len(k))
            sid[sl], xi[sl], dist[sl] = k, x_[rows, k], d[rows, k]
        va, vb = m["vinv"][sid, 0], m["vinv"][sid, 1]
        mvec = (1.0 - xi)[:, None] * nv[va] + xi[:, None] * nv[vb]
        mnorm = np.linalg.norm(mvec, axis=1)
        nrm = mvec / mnorm[:, None]
        q = A[sid] + xi[:, None] * T[sid]
        at_end = ((xi <= 0.0) & m["end_vertex"][va]) | ((xi >= 1.0) & m["end_vertex"][vb])
        far = (dist > self.config.search_radius) | at_end
        q[far] = xs[far] - self.g_far * nrm[far]
        xpa, nna = self.xp.x.array.reshape(-1, bs), self.nn.x.array.reshape(-1, bs)
        xpa[nodes], nna[nodes] = q, nrm
        self.state = dict(sid=sid, xi=xi, far=far, clamped=(xi <= 0.0) | (xi >= 1.0), n=nrm, mnorm=mnorm,
                          r=xs - A[sid], t=T[sid], L2=L2, nseg=nseg, nv=nv, snorm=snorm)

    # -- residual ----------------------------------------------------------------------------------------------
    def _slave_vector(self):
        with self._fS.localForm() as loc:
            loc.set(0.0)
        fpetsc.assemble_vector(self._fS, self._f_form)
        self._fS.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)

    def _active(self, clamped_ok=True):
        st = self.state
        sel = (self.slave["nodes"] < self.n_own) & ~st["far"]
        if not clamped_ok:
            sel &= ~st["clamped"]
        return np.flatnonzero(sel)

    def _new_matrix(self, nnz):
        M = PETSc.Mat().createAIJ(((self.nloc, self.nglob), (self.nloc, self.nglob)), nnz=(nnz, nnz), comm=self.comm)
        M.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, False)
        return M

    def _block(self, M, row_node, col_node, block):
        bs = self.bs
        M.setValues([bs * row_node + c for c in range(bs)], [bs * col_node + c for c in range(bs)],
                    np.asarray(block).ravel(), addv=PETSc.InsertMode.ADD)

    def reaction(self):
        """R_M = -N^T f_S, to be added to the residual (rows of Dirichlet dofs excluded by the caller)."""
        self._slave_vector()
        if self._N is not None:
            self._N.destroy()
        N = self._new_matrix(2)
        gseg, st, nodes = self.master["gseg"], self.state, self.slave["nodes"]
        for k in self._active():
            j = self.l2g[nodes[k]]
            ga, gb = gseg[st["sid"][k]]
            xi = st["xi"][k]
            self._block(N, j, ga, (1.0 - xi) * _I2)
            self._block(N, j, gb, xi * _I2)
        N.assemble()
        self._N = N
        N.multTranspose(self._fS, self._react)
        self._react.scale(-1.0)
        return self._react

    # -- Jacobian ------------------------------------------------------------------------------------------------
    def _dxi(self, k, j, ga, gb):
        st = self.state
        if st["clamped"][k]:
            return {}
        xi, r, t = st["xi"][k], st["r"][k], st["t"][k]
        L2 = t @ t
        return {j: t / L2, ga: (-t - r + 2.0 * xi * t) / L2, gb: (r - 2.0 * xi * t) / L2}

    def _PQ(self):
        """P = d xp / du and Q = d nn / du (rows: owned slave nodes; columns: the node and master nodes)."""
        P, Q = self._new_matrix(8), self._new_matrix(16)
        st, m, nodes = self.state, self.master, self.slave["nodes"]
        gseg, vinv, vseg = m["gseg"], m["vinv"], m["vseg"]
        L2, nseg, nv, snorm = st["L2"], st["nseg"], st["nv"], st["snorm"]

        def dn_seg(e):  # d n_e = Me (du_b - du_a)
            return (_I2 - np.outer(nseg[e], nseg[e])) @ _ROT / np.sqrt(L2[e])

        owned = nodes < self.n_own
        for k in np.flatnonzero(owned & st["far"]):  # xp = x - g_far nn: d xp = du (gap held constant)
            j = self.l2g[nodes[k]]
            self._block(P, j, j, _I2)
        for k in self._active():
            j = self.l2g[nodes[k]]
            e = st["sid"][k]
            ga, gb = gseg[e]
            xi, t, n = st["xi"][k], st["t"][k], st["n"][k]
            dxi = self._dxi(k, j, ga, gb)
            # d xp = (1 - xi) du_a + xi du_b + t d xi
            self._block(P, j, ga, (1.0 - xi) * _I2)
            self._block(P, j, gb, xi * _I2)
            for col, row in dxi.items():
                self._block(P, j, col, np.outer(t, row))
            # nn = mvec / |mvec|, mvec = (1 - xi) nv_a + xi nv_b, nv = s/|s|, s = sum of adjacent n_e
            a_v, b_v = vinv[e]
            Pn = (_I2 - np.outer(n, n)) / st["mnorm"][k]
            for w, vtx in ((1.0 - xi, a_v), (xi, b_v)):
                Pv = (_I2 - np.outer(nv[vtx], nv[vtx])) / snorm[vtx]
                for e2 in vseg[vtx]:
                    Bk = w * Pn @ Pv @ dn_seg(e2)
                    self._block(Q, j, gseg[e2][0], -Bk)
                    self._block(Q, j, gseg[e2][1], Bk)
            dm = Pn @ (nv[b_v] - nv[a_v])
            for col, row in dxi.items():
                self._block(Q, j, col, np.outer(dm, row))
        P.assemble()
        Q.assemble()
        return P, Q

    def _G(self):
        """(d N^T / d xi) f_S d xi / du: the reaction point slides along the master segment."""
        G = self._new_matrix(24)
        st, nodes, gseg = self.state, self.slave["nodes"], self.master["gseg"]
        f = self._fS.getArray(readonly=True).reshape(-1, self.bs)
        for k in self._active(clamped_ok=False):
            jl = nodes[k]
            j = self.l2g[jl]
            ga, gb = gseg[st["sid"][k]]
            for col, row in self._dxi(k, j, ga, gb).items():
                blk = np.outer(f[jl], row)
                self._block(G, ga, col, blk)    # R_a = -(1 - xi) f  ->  dR_a = + f dxi
                self._block(G, gb, col, -blk)   # R_b = -xi f        ->  dR_b = - f dxi
        G.assemble()
        return G

    def jacobian_extra(self):
        """The non-local part of the consistent Jacobian: C - N^T (J_cu + C) + G (C = J_xp P + J_nn Q)."""
        for name, M in self._mats.items():
            M.zeroEntries()
            fpetsc.assemble_matrix(M, self._forms[name])
            M.assemble()
        P, Q = self._PQ()
        C = self._mats["xp"].matMult(P)
        CQ = self._mats["nn"].matMult(Q)
        C.axpy(1.0, CQ, structure=PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN)
        self.reaction()  # f_S and N at the current point
        T = self._mats["u"].copy()
        T.axpy(1.0, C, structure=PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN)
        NT = self._N.transposeMatMult(T)
        C.axpy(-1.0, NT, structure=PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN)
        G = self._G()
        C.axpy(1.0, G, structure=PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN)
        for M in (P, Q, CQ, T, NT, G):
            M.destroy()
        return C

    # -- augmented Lagrangian, results -----------------------------------------------------------------------
    def nodal(self):
        """Nodal gap g, un-clipped pressure lam - eps g and deformed position at the local slave nodes."""
        nodes = self.slave["nodes"]
        bs = self.bs
        xdef = self.X[nodes] + self.u.x.array.reshape(-1, bs)[nodes]
        g = np.einsum("ij,ij->i", xdef - self.xp.x.array.reshape(-1, bs)[nodes], self.nn.x.array.reshape(-1, bs)[nodes])
        return g, self.lam.x.array[nodes] - self.eps * g, xdef

    def uzawa(self):
        """lam <- max(0, lam - eps g) (the pressure of the converged state); returns (max |d lam|, max lam)
        over all ranks. ``revert()`` undoes the last update."""
        nodes = self.slave["nodes"]
        _, raw, _ = self.nodal()
        new = np.maximum(raw, 0.0)
        new[self.state["far"]] = 0.0
        self._lam_before = self.lam.x.array.copy()
        change = float(np.max(np.abs(new - self.lam.x.array[nodes]), initial=0.0))
        self.lam.x.array[nodes] = new
        return (self.comm.allreduce(change, op=MPI.MAX),
                self.comm.allreduce(float(np.max(new, initial=0.0)), op=MPI.MAX))

    def revert(self):
        self.lam.x.array[:] = self._lam_before

    def profile(self):
        """(x, y, p, g) of all slave nodes (deformed positions), on every rank, sorted by x."""
        g, raw, xdef = self.nodal()
        own = (self.slave["nodes"] < self.n_own) & ~self.state["far"]
        data = np.column_stack((xdef[own], np.maximum(raw[own], 0.0), g[own]))
        data = np.concatenate(self.comm.allgather(data))
        return data[np.argsort(data[:, 0])]

    def face_profile(self):
        """All slave nodes on every rank, ordered along the face, as columns (s, x, y, p, g, far): s the
        position along the face's principal direction in the reference configuration (m, from 0), x, y the
        deformed position, p the contact pressure, g the gap (meaningless where far: no master segment within
        the search radius)."""
        g, raw, xdef = self.nodal()
        own = self.slave["nodes"] < self.n_own
        far = self.state["far"]
        data = np.column_stack((self.X[self.slave["nodes"]], xdef, np.where(far, 0.0, np.maximum(raw, 0.0)), g,
                                far.astype(float)))[own]
        data = np.concatenate(self.comm.allgather(data))
        centred = data[:, :2] - data[:, :2].mean(axis=0)
        direction = np.linalg.svd(centred, full_matrices=False)[2][0]
        direction *= np.sign(direction[np.argmax(np.abs(direction))])  # the same on any rank count
        position = centred @ direction
        order = np.argsort(position, kind="stable")
        return np.column_stack((position - position.min(), data[:, 2:]))[order]

    def quantities(self):
        g, raw, xdef = self.nodal()
        nodes, st = self.slave["nodes"], self.state
        own = (nodes < self.n_own) & ~st["far"]
        p = np.maximum(raw, 0.0)
        active = own & (raw > 0)
        # contact width: length of the (deformed) slave polyline where the linear interpolant of
        # phi = p - (E_min / h) max(g, 0) is positive: p at nodes in contact, minus the gap times the reference
        # penalty at the others, so that the edge between the last pressed and the first open node does not
        # move with the penalty parameter
        phi = p - (self.E_min / self.h) * np.maximum(g, 0.0)
        full = np.full(len(self.X), -np.inf)
        full[nodes[~st["far"]]] = phi[~st["far"]]
        seg = self.slave["segs"]
        pa, pb = full[seg[:, 0]], full[seg[:, 1]]
        xd = self.X + self.u.x.array.reshape(-1, self.bs)
        length = np.linalg.norm(xd[seg[:, 1]] - xd[seg[:, 0]], axis=1)
        frac = np.where((pa > 0) & (pb > 0), 1.0, 0.0)
        one = (pa > 0) != (pb > 0)
        hi, lo = np.maximum(pa[one], pb[one]), np.minimum(pa[one], pb[one])
        frac[one] = hi / (hi - lo)
        comm = self.comm
        width = comm.allreduce(float(np.sum(frac * length)), op=MPI.SUM)
        force = [comm.allreduce(fem.assemble_scalar(f), op=MPI.SUM) for f in self._force_forms]
        pmax = comm.allreduce(float(np.max(p[own], initial=0.0)), op=MPI.MAX)
        pmin = comm.allreduce(float(np.min(p[active], initial=np.inf)), op=MPI.MIN)
        gmin = comm.allreduce(float(np.min(g[own], initial=np.inf)), op=MPI.MIN)
        x = self.prefix
        # The mean pressure over the zone: on P2 faces the node-to-segment pressure alternates between vertex
        # and mid-edge nodes inside a wide zone (measured +-30% in the mitral run), which the maximum picks up
        # and the force per width does not (mesh-converged where the maximum is not).
        mean = float(np.hypot(*force)) / width if width > 0 else 0.0
        # The peak: the largest mean pressure over one slave facet, the nodal maximum without that alternation
        # (mitral run at 0.3 s: nodal max 32.4 kPa at refinement 0, 25.4 at 1 and 2; facet peak 25.2, 24.8, 24.8).
        # It averages over a facet: on a zone narrower than one facet (first touch) it is below the mean.
        per_facet = []
        for form in self._facet_forms:
            vector = fem.assemble_vector(form)
            vector.scatter_reverse(la.InsertMode.add)
            per_facet.append(vector.array[:self._n_cells_own])
        loaded = per_facet[1] > 0
        peak = comm.allreduce(float(np.max(per_facet[0][loaded] / per_facet[1][loaded], initial=0.0)), op=MPI.MAX)
        return {f"{x}_pressure_max": pmax, f"{x}_pressure_min": pmin if np.isfinite(pmin) else 0.0,
                f"{x}_pressure_mean": mean, f"{x}_pressure_peak": peak,
                f"{x}_width": width, f"{x}_force_x": force[0], f"{x}_force_y": force[1],
                f"{x}_force": float(np.hypot(*force)), f"{x}_min_gap": gmin if np.isfinite(gmin) else self.g_far}

    def names(self):
        return [f"{self.prefix}_{n}" for n in ("pressure_max", "pressure_min", "pressure_mean", "pressure_peak",
                                               "width", "force_x", "force_y", "force", "min_gap")]


class Contact:
    """All contact pairs of a solid scene: a contributor of the nonlinear solver (``prepare``,
    ``add_to_residual``, ``add_to_jacobian``), a 'physics' of the time loop (state, outputs) and an evaluator
    of the per-step quantities."""

    name = "contact"
    output_fields = ("contact_pressure",)

    def __init__(self, scene, solid, own_slave_term=False):
        """``own_slave_term``: the slave term is assembled here (on the solid mesh) and added to the solid
        block of the residual and Jacobian, instead of joining the solid residual form (coupled scenes, whose
        forms live on the parent mesh)."""
        config = scene.contact
        self.own_slave_term = own_slave_term
        self.config = config
        msh = solid.domain.mesh
        self.comm = msh.comm
        single = len(config.pairs) == 1
        self.pairs = [ContactPair(i, pair, config, solid, scene.solid.materials,
                                  "contact" if single else f"contact_{pair.slave}")
                      for i, pair in enumerate(config.pairs)]
        self.residual = sum((p.residual for p in self.pairs[1:]), self.pairs[0].residual)
        self.unknowns, self.residuals, self.bcs = [], [], []
        self.solid_bcs = solid.bcs
        self.pressure = fem.Function(self.pairs[0].lam.function_space, name="contact_pressure")
        self.solid = solid
        self._mask = None
        # det F per cell (P1: constant): St. Venant-Kirchhoff has zero energy for reflections, so an element
        # turned inside out by a first Newton step that overshoots into the other body is a spurious
        # equilibrium; a solve that ends with one is reported as not converged (the load step is split)
        D0 = fem.functionspace(msh, ("DG", 0))
        self._det = fem.Function(D0)
        points = D0.element.interpolation_points
        self._det_expr = fem.Expression(ufl.det(ufl.Identity(2) + ufl.grad(solid.displacement)),
                                        points() if callable(points) else points)
        self.al_iterations = 0
        self.timers = {"search": 0.0, "residual": 0.0, "jacobian": 0.0}

    def check_not_wetted(self, parent):
        """Coupled scenes: every contact facet must be an exterior facet of the parent mesh (no fluid cell on
        its other side)."""
        msh = parent.mesh
        f2c = msh.topology.connectivity(1, 2)
        n_own = msh.topology.index_map(1).size_local
        bad = []
        for p in self.pairs:
            for name in (p.slave_name, p.master_name):
                facets = parent.facet_tags.find(parent.facet_ids[name])
                if any(len(f2c.links(f)) != 1 for f in facets[facets < n_own]):
                    bad.append(name)
        bad = sorted(set().union(*self.comm.allgather(set(bad))))
        if bad:
            raise ConfigError("contact.pairs", f"{bad} touch fluid cells: contact surfaces must be solid boundaries "
                              "the fluid does not wet")

    # -- solver contributor --------------------------------------------------------------------------------------
    def _dirichlet_mask(self):
        if self._mask is None:
            V = self.pairs[0].V
            m = fem.Function(V)
            m.x.array[:] = 1.0
            for bc in self.solid_bcs:
                bc.set(m.x.array, None, 0.0)
            self._mask = fpetsc.create_vector(V)
            with self._mask.localForm() as loc:
                loc.array[:] = m.x.array
        return self._mask

    def prepare(self):
        t0 = time.perf_counter()
        self.solid.displacement.x.scatter_forward()
        for p in self.pairs:
            p.prepare()
        self.timers["search"] += time.perf_counter() - t0

    def attach(self, local_offset: int, ownership_start: int):
        """Where the solid displacement sits in the solver's (possibly blocked, kind="mpi") system: its owned dofs
        start at ``local_offset`` of this rank's rows, which start at global row ``ownership_start`` (both from
        the solver: ``NonlinearSolver.block_offsets`` and ``ownership_start``).

        The map from the solid's own global dof numbers to the monolithic ones is gathered onto every rank (a
        few thousand entries in 2D), so master dofs owned by another rank are addressed correctly."""
        p0 = self.pairs[0]
        offset, rstart = int(local_offset), int(ownership_start)
        self._local_offset = offset
        own_solid = p0.rstart + np.arange(p0.nloc, dtype=np.int64)
        own_mono = rstart + offset + np.arange(p0.nloc, dtype=np.int64)
        full = np.full(p0.nglob, -1, dtype=np.int64)
        for s_, m_ in zip(self.comm.allgather(own_solid), self.comm.allgather(own_mono)):
            full[s_] = m_
        if np.any(full < 0):
            raise RuntimeError("contact: the solid block's dof map onto the system is incomplete")
        self._to_system = full.astype(PETSc.IntType)

    def _system_map(self):
        if getattr(self, "_to_system", None) is None:  # a single-field system: the identity
            p0 = self.pairs[0]
            self._local_offset = 0
            self._to_system = np.arange(p0.nglob, dtype=PETSc.IntType)
        return self._to_system

    def add_to_residual(self, b):
        t0 = time.perf_counter()
        mask = self._dirichlet_mask()
        self._system_map()
        nloc = self.pairs[0].nloc
        for p in self.pairs:
            r = p.reaction()  # also assembles the slave vector f_S at the current point
            if self.own_slave_term:
                r.axpy(1.0, p._fS)
            r.pointwiseMult(r, mask)
            with b.localForm() as loc:  # owned entries first: block k's at its local offset
                loc.array[self._local_offset:self._local_offset + nloc] += r.getArray(readonly=True)[:nloc]
        b.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        self.timers["residual"] += time.perf_counter() - t0

    def add_to_jacobian(self, A):
        t0 = time.perf_counter()
        mask = self._dirichlet_mask()
        to_system = self._system_map()
        rstart = self.pairs[0].rstart
        for p in self.pairs:
            E = p.jacobian_extra()
            if self.own_slave_term:  # d f_S / du through u itself (DOLFINx assembles it in solid-only scenes)
                E.axpy(1.0, p._mats["u"], structure=PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN)
            E.diagonalScale(mask, mask)  # Dirichlet rows and columns stay DOLFINx's
            ai, aj, av = E.getValuesCSR()
            for i in np.flatnonzero(np.diff(ai)):
                cols, vals = aj[ai[i]:ai[i + 1]], av[ai[i]:ai[i + 1]]
                keep = vals != 0.0
                if keep.any():
                    A.setValues(to_system[[rstart + i]], to_system[cols[keep]], vals[keep], addv=PETSc.InsertMode.ADD)
            E.destroy()
        A.assemble()
        self.timers["jacobian"] += time.perf_counter() - t0

    # -- the solve: penalty, or augmented Lagrangian (Uzawa around Newton) ------------------------------------
    def min_jacobian(self) -> float:
        self._det.interpolate(self._det_expr)
        n = self._det.function_space.dofmap.index_map.size_local
        return self.comm.allreduce(float(np.min(self._det.x.array[:n], initial=np.inf)), op=MPI.MIN)

    def _checked(self, report: SolveReport) -> SolveReport:
        if report.converged and self.min_jacobian() <= 0.0:
            return SolveReport(False, PETSc.SNES.ConvergedReason.DIVERGED_FUNCTION_DOMAIN, report.iterations,
                               report.residual_norms, report.wall_time)
        return report

    def solve(self, solver) -> SolveReport:
        report = self._checked(solver.solve())
        if self.config.method == "penalty" or not report.converged:
            return report
        iterations, wall, history = report.iterations, report.wall_time, list(report.residual_norms)
        self.al_iterations = 0
        for k in range(self.config.al_max_iterations):
            changes = [p.uzawa() for p in self.pairs]
            self.al_iterations = k + 1
            # relative change, with a floor of 1e-10 E_min (round-off of a touching point under zero load)
            floors = [1e-10 * p.E_min for p in self.pairs]
            if all(dl <= self.config.al_tolerance * max(lmax, floor) for (dl, lmax), floor in zip(changes, floors)):
                # converged: keep the multiplier the last solve used, so that the reported pressure
                # max(0, lam - eps g) is the one in equilibrium with the displacement
                for p in self.pairs:
                    p.revert()
                break
            report = self._checked(solver.solve())
            iterations += report.iterations
            wall += report.wall_time
            history += report.residual_norms
            if not report.converged:
                break
        else:
            report = SolveReport(False, report.reason, iterations, history, wall)
            return report
        return SolveReport(report.converged, report.reason, iterations, history, wall, report.at_roundoff)

    def too_deep(self, values: dict[str, float]):
        """(slave, master, depth, bound) of the first pair whose deepest penetration (from this step's quantities)
        exceeds contact.max_penetration x h, the pair's smallest slave facet length; None if none does."""
        for p in self.pairs:
            depth, bound = -values[f"{p.prefix}_min_gap"], self.config.max_penetration * p.h
            if depth > bound:
                return p.slave_name, p.master_name, depth, bound
        return None

    # -- the time loop's physics interface -----------------------------------------------------------------------
    def named_state(self):
        """The augmented-Lagrangian multipliers (the unknowns of the Newton solve are the solid's)."""
        return {f"contact_multiplier_{i}": p.lam for i, p in enumerate(self.pairs)}

    def update_loads(self, t, load_factor):
        pass

    def dofs(self):
        return {}

    def field(self, name):
        return {"contact_pressure": self.pressure}[name]

    # -- evaluator: quantities per step --------------------------------------------------------------------------
    @property
    def names(self):
        return [n for p in self.pairs for n in p.names()] + ["contact_al_iterations"]

    def __call__(self):
        values = {}
        self.solid.displacement.x.scatter_forward()
        self.pressure.x.array[:] = 0.0
        for p in self.pairs:
            p.prepare()
            values.update(p.quantities())
            _, raw, _ = p.nodal()
            nodes = p.slave["nodes"]
            self.pressure.x.array[nodes] += np.where(p.state["far"], 0.0, np.maximum(raw, 0.0))
        values["contact_al_iterations"] = float(self.al_iterations)
        return values
