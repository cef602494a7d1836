"""Unit tests of the pure-UFL weak forms in mitral_fsi.forms, each against an independent reference.

- Navier-Stokes and static large-deformation elasticity: manufactured solutions (body force computed
  symbolically in UFL from the exact fields), checked by the observed convergence rates of P2-P1 / P2.
- Poiseuille flow lies in the P2-P1 space and solves steady Navier-Stokes exactly: reproduced to rounding.
- The time-derivative and pressure-traction terms: totals checked against integrals computed by hand.
- Saint Venant-Kirchhoff: homogeneous deformations against F S(E) computed with numpy, and zero stress
  under a rigid rotation.
- Jacobians by ufl.derivative: against central finite differences of the residual, plus a Taylor test.

All scalars and norms are reduced over MPI.COMM_WORLD, so the file runs serially and under mpiexec.
"""
import dolfinx_solver  # noqa: F401  (must come before dolfinx/petsc4py: loads the mpich wheel's libmpi)

import math

import numpy as np
import pytest
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI
from petsc4py import PETSc

import basix.ufl
import dolfinx.fem.petsc

from mitral_fsi.forms import fluid, kinematics, materials, solid

comm = MPI.COMM_WORLD

NEWTON_OPTIONS = {
    "snes_type": "newtonls",
    "snes_linesearch_type": "none",
    "snes_rtol": 1e-12,
    "snes_atol": 1e-12,
    "snes_stol": 0.0,
    "snes_max_it": 20,
    "snes_error_if_not_converged": True,
    "ksp_type": "preonly",
    "pc_type": "lu",
    "pc_factor_mat_solver_type": "mumps",
    "ksp_error_if_not_converged": True,
}
# Error integrals of non-polynomial exact fields: a quadrature degree well above the discrete degree, so the
# quadrature error stays far below the discretisation error on the finest mesh.
ERROR_QUADRATURE = {"quadrature_degree": 10}


def global_sum(form):
    return comm.allreduce(fem.assemble_scalar(fem.form(form)), op=MPI.SUM)


def l2_norm(expression, metadata=None):
    dx = ufl.dx(metadata=metadata or {})
    return math.sqrt(global_sum(ufl.inner(expression, expression) * dx))


def observed_rates(mesh_sizes, errors):
    return [math.log(errors[i] / errors[i + 1]) / math.log(mesh_sizes[i + 1] / mesh_sizes[i])
            for i in range(len(errors) - 1)]


def boundary_dofs(space_pair_or_space, msh):
    """Dofs on the whole exterior boundary."""
    fdim = msh.topology.dim - 1
    msh.topology.create_connectivity(fdim, msh.topology.dim)
    return fem.locate_dofs_topological(space_pair_or_space, fdim, mesh.exterior_facet_indices(msh.topology))


def taylor_hood_space(msh):
    P2 = basix.ufl.element("Lagrange", msh.basix_cell(), 2, shape=(msh.geometry.dim,))
    P1 = basix.ufl.element("Lagrange", msh.basix_cell(), 1)
    return fem.functionspace(msh, basix.ufl.mixed_element([P2, P1]))


def solve_navier_stokes(msh, rho, mu, exact_velocity_numpy, pinned_pressure, body_force=None, prefix="ns_"):
    """Steady Navier-Stokes in P2-P1 with Dirichlet velocity on the whole boundary and the pressure pinned at
    the corner (0, 0) (the pressure is otherwise determined only up to a constant)."""
    W = taylor_hood_space(msh)
    V, _ = W.sub(0).collapse()
    Q, _ = W.sub(1).collapse()
    boundary_velocity = fem.Function(V)
    boundary_velocity.interpolate(exact_velocity_numpy)
    velocity_bc = fem.dirichletbc(boundary_velocity, boundary_dofs((W.sub(0), V), msh), W.sub(0))
    corner_pressure = fem.Function(Q)
    corner_pressure.x.array[:] = pinned_pressure
    corner_dofs = fem.locate_dofs_geometrical(
        (W.sub(1), Q), lambda x: np.isclose(x[0], 0.0) & np.isclose(x[1], 0.0))
    pressure_bc = fem.dirichletbc(corner_pressure, corner_dofs, W.sub(1))

    w = fem.Function(W)
    u, p = ufl.split(w)
    v, q = ufl.TestFunctions(W)
    residual = (fluid.momentum_residual(u, p, v, rho, mu, ufl.dx, body_force=body_force)
                + fluid.continuity_residual(u, q, ufl.dx))
    problem = dolfinx.fem.petsc.NonlinearProblem(
        residual, w, bcs=[velocity_bc, pressure_bc], petsc_options_prefix=prefix, petsc_options=NEWTON_OPTIONS)
    problem.solve()
    assert problem.solver.getConvergedReason() > 0
    newton_iterations = problem.solver.getIterationNumber()
    return w, newton_iterations


# ---------------------------------------------------------------------------------------------------------------
# 1. Navier-Stokes manufactured solution
# ---------------------------------------------------------------------------------------------------------------

def ns_exact_fields(x, module):
    """Velocity from the stream function psi = sin(pi x)^2 sin(pi y)^2 / pi (so div u = 0 exactly) and a
    smooth pressure; ``module`` is ufl (symbolic) or np (for interpolation)."""
    pi = math.pi
    s, c = module.sin, module.cos
    # u = (d psi / dy, -d psi / dx)
    ux = 2.0 * s(pi * x[0]) ** 2 * s(pi * x[1]) * c(pi * x[1])
    uy = -2.0 * s(pi * x[0]) * c(pi * x[0]) * s(pi * x[1]) ** 2
    p = c(pi * x[0]) * s(pi * x[1]) + x[0] * x[1]
    return ux, uy, p


def test_navier_stokes_manufactured_solution_converges_at_taylor_hood_rates():
    # Peak velocity 1, length 1, rho / mu = 10: Re ~ 10, so convection is a first-order part of f. rho != 1, so
    # a body force missing its factor rho would spoil the convergence.
    rho_value, mu_value = 2.0, 0.2
    mesh_sizes = [8, 16, 32]
    velocity_l2, velocity_h1, pressure_l2, newton_iterations = [], [], [], []
    for n in mesh_sizes:
        msh = mesh.create_unit_square(comm, n, n, mesh.CellType.triangle)
        rho = fem.Constant(msh, PETSc.ScalarType(rho_value))
        mu = fem.Constant(msh, PETSc.ScalarType(mu_value))
        x = ufl.SpatialCoordinate(msh)
        ux, uy, p_exact = ns_exact_fields(x, ufl)
        u_exact = ufl.as_vector((ux, uy))
        # Strong form: rho (grad u) u - div sigma(u, p) = rho f, with f per unit mass.
        force_per_mass = (rho * ufl.grad(u_exact) * u_exact
                          - ufl.div(fluid.cauchy_stress(u_exact, p_exact, mu))) / rho

        def exact_velocity_numpy(xx):
            exact = ns_exact_fields(xx, np)
            return np.vstack((exact[0], exact[1]))

        pinned = ns_exact_fields(np.zeros(2), np)[2]
        w, iterations = solve_navier_stokes(msh, rho, mu, exact_velocity_numpy, pinned,
                                            body_force=force_per_mass, prefix=f"test_forms_ns_mms_{n}_")
        u_h, p_h = ufl.split(w)
        velocity_l2.append(l2_norm(u_h - u_exact, ERROR_QUADRATURE))
        velocity_h1.append(l2_norm(ufl.grad(u_h - u_exact), ERROR_QUADRATURE))
        pressure_l2.append(l2_norm(p_h - p_exact, ERROR_QUADRATURE))
        newton_iterations.append(iterations)

    report = (f"N={mesh_sizes} |u|L2={velocity_l2} |u|H1={velocity_h1} |p|L2={pressure_l2} "
              f"rates uL2={observed_rates(mesh_sizes, velocity_l2)} uH1={observed_rates(mesh_sizes, velocity_h1)} "
              f"pL2={observed_rates(mesh_sizes, pressure_l2)} newton={newton_iterations}")
    print(report)
    assert min(observed_rates(mesh_sizes, velocity_l2)) >= 2.8, report
    assert min(observed_rates(mesh_sizes, velocity_h1)) >= 1.8, report
    assert min(observed_rates(mesh_sizes, pressure_l2)) >= 1.8, report
    # An exact Jacobian from ufl.derivative: Newton from zero converges in a handful of steps at Re ~ 10.
    assert max(newton_iterations) <= 6, report


def test_poiseuille_flow_is_reproduced_to_rounding():
    """u = (4 U y (1 - y), 0), p = -8 mu U x solves steady Navier-Stokes with f = 0 ((grad u) u = 0) and lies
    in P2-P1, so the discrete solution equals it up to rounding; a wrong sign in any term would break it."""
    rho_value, mu_value, peak_velocity = 1.0, 0.1, 1.0
    msh = mesh.create_unit_square(comm, 6, 6, mesh.CellType.triangle)
    rho = fem.Constant(msh, PETSc.ScalarType(rho_value))
    mu = fem.Constant(msh, PETSc.ScalarType(mu_value))
    w, _ = solve_navier_stokes(
        msh, rho, mu,
        lambda xx: np.vstack((4.0 * peak_velocity * xx[1] * (1.0 - xx[1]), np.zeros(xx.shape[1]))),
        pinned_pressure=0.0, prefix="test_forms_poiseuille_")
    x = ufl.SpatialCoordinate(msh)
    u_exact = ufl.as_vector((4.0 * peak_velocity * x[1] * (1.0 - x[1]), 0.0))
    p_exact = -8.0 * mu_value * peak_velocity * x[0]
    u_h, p_h = ufl.split(w)
    assert l2_norm(u_h - u_exact) < 1e-11
    assert l2_norm(p_h - p_exact) < 1e-11


# ---------------------------------------------------------------------------------------------------------------
# 2. The time-derivative term
# ---------------------------------------------------------------------------------------------------------------

def owned_component_sums(vector, space):
    """Sum of the owned entries of each vector component of an assembled residual, over all ranks. By the
    partition of unity of the Lagrange basis this is the residual tested with the constant unit vector e_i."""
    vector.scatter_reverse(dolfinx.la.InsertMode.add)
    block_size = space.dofmap.index_map_bs
    owned = vector.array[: space.dofmap.index_map.size_local * block_size].reshape(-1, block_size)
    return comm.allreduce(owned.sum(axis=0), op=MPI.SUM)


def test_velocity_rate_adds_rho_times_rate_tested_with_v():
    """The residual with ``velocity_rate`` a minus the steady one, at a non-trivial (u, p), tested with e_x and
    e_y: rho int a dx computed by hand, for a = (x y, x^2) on the unit square -> rho (1/4, 1/3)."""
    rho_value = 1.7
    msh = mesh.create_unit_square(comm, 5, 4, mesh.CellType.triangle)
    W = taylor_hood_space(msh)
    V, _ = W.sub(0).collapse()
    rho = fem.Constant(msh, PETSc.ScalarType(rho_value))
    mu = fem.Constant(msh, PETSc.ScalarType(0.3))
    x = ufl.SpatialCoordinate(msh)
    u = ufl.as_vector((ufl.sin(x[0] + 2 * x[1]), x[0] * x[1] ** 2))
    p = ufl.cos(x[0] * x[1])
    v = ufl.TestFunction(V)
    rate = ufl.as_vector((x[0] * x[1], x[0] ** 2))
    with_rate = fem.form(fluid.momentum_residual(u, p, v, rho, mu, ufl.dx, velocity_rate=rate))
    steady = fem.form(fluid.momentum_residual(u, p, v, rho, mu, ufl.dx))
    difference = (owned_component_sums(fem.assemble_vector(with_rate), V)
                  - owned_component_sums(fem.assemble_vector(steady), V))
    np.testing.assert_allclose(difference, rho_value * np.array([1.0 / 4.0, 1.0 / 3.0]), rtol=1e-12, atol=0.0)


def test_solid_acceleration_adds_rho_times_acceleration_tested_with_eta():
    """The same check for the inertia term of the solid, at a non-trivial displacement."""
    rho_value = 2.3
    msh = mesh.create_unit_square(comm, 5, 4, mesh.CellType.triangle)
    V = fem.functionspace(msh, ("Lagrange", 2, (2,)))
    material = materials.SaintVenantKirchhoff(
        lame_lambda=fem.Constant(msh, PETSc.ScalarType(LAME_LAMBDA)),
        shear_modulus=fem.Constant(msh, PETSc.ScalarType(SHEAR_MODULUS)))
    rho = fem.Constant(msh, PETSc.ScalarType(rho_value))
    x = ufl.SpatialCoordinate(msh)
    d = ufl.as_vector((0.2 * ufl.sin(x[0] + 2 * x[1]), 0.1 * x[0] * x[1] ** 2))
    eta = ufl.TestFunction(V)
    acceleration = ufl.as_vector((x[0] * x[1], x[0] ** 2))
    dynamic = fem.form(solid.solid_residual(d, eta, material, rho, ufl.dx, acceleration=acceleration))
    static = fem.form(solid.solid_residual(d, eta, material, rho, ufl.dx))
    difference = (owned_component_sums(fem.assemble_vector(dynamic), V)
                  - owned_component_sums(fem.assemble_vector(static), V))
    np.testing.assert_allclose(difference, rho_value * np.array([1.0 / 4.0, 1.0 / 3.0]), rtol=1e-12, atol=0.0)


def smooth_fluid_state(n):
    """A non-trivial Taylor-Hood state on an n x n unit square: (mesh, w, (u, p), (v, q))."""
    msh = mesh.create_unit_square(comm, n, n, mesh.CellType.triangle)
    W = taylor_hood_space(msh)
    w = fem.Function(W)
    w.sub(0).interpolate(lambda x: np.vstack((np.sin(2.0 * x[0] + x[1]), x[0] * x[1] ** 2)))
    w.sub(1).interpolate(lambda x: np.cos(x[0] * x[1]))
    u, p = ufl.split(w)
    v, q = ufl.TestFunctions(W)
    return msh, w, (u, p), (v, q)


def test_stokes_limit_jacobian_is_symmetric():
    """With a frozen zero convective velocity the linearised fluid system is the Stokes saddle point
    [[A, B^T], [B, 0]] with A symmetric: the module's sign convention for the continuity residual (and the use
    of ``convective_velocity`` in place of u) must make the assembled Jacobian symmetric, at a state u != 0."""
    msh, w, (u, p), (v, q) = smooth_fluid_state(4)
    rho = fem.Constant(msh, PETSc.ScalarType(1.0))
    mu = fem.Constant(msh, PETSc.ScalarType(0.1))
    frozen_zero_velocity = fem.Constant(msh, PETSc.ScalarType((0.0, 0.0)))
    residual = (fluid.momentum_residual(u, p, v, rho, mu, ufl.dx, convective_velocity=frozen_zero_velocity)
                + fluid.continuity_residual(u, q, ufl.dx))
    jacobian = dolfinx.fem.petsc.assemble_matrix(
        fem.form(ufl.derivative(residual, w, ufl.TrialFunction(w.function_space))))
    jacobian.assemble()
    transpose = jacobian.copy()
    transpose.transpose()
    asymmetry = jacobian.copy()
    asymmetry.axpy(-1.0, transpose)
    relative_asymmetry = asymmetry.norm(PETSc.NormType.FROBENIUS) / jacobian.norm(PETSc.NormType.FROBENIUS)
    assert relative_asymmetry < 1e-13, relative_asymmetry


# ---------------------------------------------------------------------------------------------------------------
# 3. Pressure traction on a tagged boundary piece
# ---------------------------------------------------------------------------------------------------------------

def test_pressure_traction_total_force_on_tagged_edges():
    """A constant pressure P on the right edge (n = e_x, length 1) and on the top edge (n = e_y, length 2),
    each tagged in a meshtags: the term tested with e_x, e_y must give the traction -P n times the length."""
    pressure_value = 2.5
    right_tag, top_tag = 1, 2
    msh = mesh.create_rectangle(comm, [np.array([0.0, 0.0]), np.array([2.0, 1.0])], [8, 4],
                                mesh.CellType.triangle)
    fdim = msh.topology.dim - 1
    right = mesh.locate_entities_boundary(msh, fdim, lambda x: np.isclose(x[0], 2.0))
    top = mesh.locate_entities_boundary(msh, fdim, lambda x: np.isclose(x[1], 1.0))
    facets = np.concatenate((right, top))
    tags = np.concatenate((np.full_like(right, right_tag), np.full_like(top, top_tag)))
    order = np.argsort(facets)
    facet_tags = mesh.meshtags(msh, fdim, facets[order], tags[order])
    ds = ufl.Measure("ds", domain=msh, subdomain_data=facet_tags)
    n = ufl.FacetNormal(msh)
    pressure = fem.Constant(msh, PETSc.ScalarType(pressure_value))
    V = fem.functionspace(msh, ("Lagrange", 2, (2,)))
    v = ufl.TestFunction(V)
    # As the docstring says, the residual carries the term with a minus sign: +P n . v.
    on_right = owned_component_sums(fem.assemble_vector(fem.form(-fluid.pressure_traction(pressure, v, n, ds(right_tag)))), V)
    on_top = owned_component_sums(fem.assemble_vector(fem.form(-fluid.pressure_traction(pressure, v, n, ds(top_tag)))), V)
    np.testing.assert_allclose(on_right, [pressure_value * 1.0, 0.0], rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(on_top, [0.0, pressure_value * 2.0], rtol=1e-13, atol=1e-13)


# ---------------------------------------------------------------------------------------------------------------
# 4. Saint Venant-Kirchhoff algebra for homogeneous deformations
# ---------------------------------------------------------------------------------------------------------------

LAME_LAMBDA, SHEAR_MODULUS = 2.0, 0.7


def svk_second_piola_numpy(F):
    E = 0.5 * (F.T @ F - np.eye(2))
    return LAME_LAMBDA * np.trace(E) * np.eye(2) + 2.0 * SHEAR_MODULUS * E


def homogeneous_displacement(msh, F):
    """d = (F - I) X in P1: linear, hence interpolated exactly, and grad d = F - I on every cell."""
    V = fem.functionspace(msh, ("Lagrange", 1, (2,)))
    d = fem.Function(V)
    displacement_gradient = F - np.eye(2)
    d.interpolate(lambda x: displacement_gradient @ x[:2])
    return d


def integrated_tensor(tensor, msh):
    """The component-wise integral of a 2x2 tensor over the unit square, i.e. its value if homogeneous."""
    return np.array([[global_sum(tensor[i, j] * ufl.dx(domain=msh)) for j in range(2)] for i in range(2)])


_rotation_angle = 0.7
ROTATION = np.array([[math.cos(_rotation_angle), -math.sin(_rotation_angle)],
                     [math.sin(_rotation_angle), math.cos(_rotation_angle)]])
HOMOGENEOUS_DEFORMATIONS = {
    "uniaxial_stretch": np.array([[1.3, 0.0], [0.0, 1.0]]),
    "simple_shear": np.array([[1.0, 0.4], [0.0, 1.0]]),
    "stretch_shear_rotation": ROTATION @ np.array([[1.2, 0.3], [0.0, 0.9]]),
}


@pytest.fixture(scope="module")
def unit_square_coarse():
    return mesh.create_unit_square(comm, 3, 3, mesh.CellType.triangle)


@pytest.fixture(scope="module")
def svk_material(unit_square_coarse):
    return materials.SaintVenantKirchhoff(
        lame_lambda=fem.Constant(unit_square_coarse, PETSc.ScalarType(LAME_LAMBDA)),
        shear_modulus=fem.Constant(unit_square_coarse, PETSc.ScalarType(SHEAR_MODULUS)))


@pytest.mark.parametrize("name", list(HOMOGENEOUS_DEFORMATIONS))
def test_svk_first_piola_matches_hand_computed_F_S(name, unit_square_coarse, svk_material):
    F = HOMOGENEOUS_DEFORMATIONS[name]
    d = homogeneous_displacement(unit_square_coarse, F)
    P_assembled = integrated_tensor(solid.first_piola_kirchhoff(d, svk_material), unit_square_coarse)
    P_expected = F @ svk_second_piola_numpy(F)
    np.testing.assert_allclose(P_assembled, P_expected, rtol=1e-12, atol=1e-12 * np.abs(P_expected).max())


@pytest.mark.parametrize("name", list(HOMOGENEOUS_DEFORMATIONS))
def test_cauchy_from_second_piola_is_symmetric_and_matches_push_forward(name, unit_square_coarse, svk_material):
    F_numpy = HOMOGENEOUS_DEFORMATIONS[name]
    d = homogeneous_displacement(unit_square_coarse, F_numpy)
    F = kinematics.deformation_gradient(d)
    S = svk_material.second_piola_kirchhoff(kinematics.green_lagrange_strain(F))
    sigma = integrated_tensor(kinematics.cauchy_from_second_piola(F, S), unit_square_coarse)
    sigma_expected = F_numpy @ svk_second_piola_numpy(F_numpy) @ F_numpy.T / np.linalg.det(F_numpy)
    scale = np.abs(sigma_expected).max()
    np.testing.assert_allclose(sigma, sigma_expected, rtol=1e-12, atol=1e-12 * scale)
    assert abs(sigma[0, 1] - sigma[1, 0]) <= 1e-12 * scale


def test_svk_stress_vanishes_under_rigid_rotation(unit_square_coarse, svk_material):
    """Frame indifference: F = R (a rotation by 0.7 rad) gives E = 0, so P = R S = 0 although grad d != 0."""
    d = homogeneous_displacement(unit_square_coarse, ROTATION)
    P = integrated_tensor(solid.first_piola_kirchhoff(d, svk_material), unit_square_coarse)
    # A linear-elastic stress of the same grad d would be of order the moduli (grad d ~ 0.6): 1e-12 is tight.
    assert np.abs(P).max() < 1e-12 * max(LAME_LAMBDA, SHEAR_MODULUS)


# ---------------------------------------------------------------------------------------------------------------
# 5. Static large-deformation solid: manufactured solution
# ---------------------------------------------------------------------------------------------------------------

def solid_exact_displacement(x, module):
    """A smooth displacement with |grad d| up to ~0.3: a genuinely nonlinear SVK response."""
    return (0.1 * module.sin(math.pi * x[0]) * module.sin(math.pi * x[1]) + 0.05 * x[0] ** 2,
            0.1 * x[0] * x[1] ** 2 + 0.05 * module.cos(0.5 * math.pi * x[0]))


def test_static_svk_manufactured_solution_converges_at_p2_rates():
    rho_value = 2.0
    mesh_sizes = [8, 16, 32]
    displacement_l2, displacement_h1 = [], []
    for n in mesh_sizes:
        msh = mesh.create_unit_square(comm, n, n, mesh.CellType.triangle)
        material = materials.SaintVenantKirchhoff(
            lame_lambda=fem.Constant(msh, PETSc.ScalarType(LAME_LAMBDA)),
            shear_modulus=fem.Constant(msh, PETSc.ScalarType(SHEAR_MODULUS)))
        rho = fem.Constant(msh, PETSc.ScalarType(rho_value))
        x = ufl.SpatialCoordinate(msh)
        d_exact = ufl.as_vector(solid_exact_displacement(x, ufl))
        # Strong form of int P : grad eta - rho g . eta = 0 is -div P = rho g.
        body_acceleration = -ufl.div(solid.first_piola_kirchhoff(d_exact, material)) / rho

        V = fem.functionspace(msh, ("Lagrange", 2, (2,)))
        boundary_displacement = fem.Function(V)
        boundary_displacement.interpolate(lambda xx: np.vstack(solid_exact_displacement(xx, np)))
        bc = fem.dirichletbc(boundary_displacement, boundary_dofs(V, msh))
        d = fem.Function(V)
        residual = solid.solid_residual(d, ufl.TestFunction(V), material, rho, ufl.dx,
                                        body_acceleration=body_acceleration)
        problem = dolfinx.fem.petsc.NonlinearProblem(
            residual, d, bcs=[bc], petsc_options_prefix=f"test_forms_svk_mms_{n}_", petsc_options=NEWTON_OPTIONS)
        problem.solve()
        assert problem.solver.getConvergedReason() > 0
        displacement_l2.append(l2_norm(d - d_exact, ERROR_QUADRATURE))
        displacement_h1.append(l2_norm(ufl.grad(d - d_exact), ERROR_QUADRATURE))

    report = (f"N={mesh_sizes} |d|L2={displacement_l2} |d|H1={displacement_h1} "
              f"rates L2={observed_rates(mesh_sizes, displacement_l2)} H1={observed_rates(mesh_sizes, displacement_h1)}")
    print(report)
    assert min(observed_rates(mesh_sizes, displacement_l2)) >= 2.8, report
    assert min(observed_rates(mesh_sizes, displacement_h1)) >= 1.8, report


# ---------------------------------------------------------------------------------------------------------------
# 6. Linearisation: ufl.derivative against finite differences of the residual
# ---------------------------------------------------------------------------------------------------------------

def random_owned_direction(function, seed):
    """A random perturbation of every owned dof (seeded per rank), made consistent on ghosts."""
    direction = fem.Function(function.function_space)
    index_map = function.function_space.dofmap.index_map
    owned_size = index_map.size_local * function.function_space.dofmap.index_map_bs
    direction.x.array[:owned_size] = np.random.default_rng(seed + comm.rank).uniform(-1.0, 1.0, owned_size)
    direction.x.scatter_forward()
    return direction


def assembled_residual(residual_form):
    vector = dolfinx.fem.petsc.assemble_vector(residual_form)
    vector.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    return vector


def check_jacobian_against_finite_differences(residual, state, step):
    """Returns (|J delta - central FD| / |J delta|, Taylor remainders at step and step/2 for a larger step)."""
    jacobian_form = fem.form(ufl.derivative(residual, state, ufl.TrialFunction(state.function_space)))
    residual_form = fem.form(residual)
    jacobian = dolfinx.fem.petsc.assemble_matrix(jacobian_form)
    jacobian.assemble()
    direction = random_owned_direction(state, seed=1234)
    jacobian_times_direction = jacobian.createVecLeft()
    jacobian.mult(direction.x.petsc_vec, jacobian_times_direction)

    base_state = state.x.array.copy()

    def residual_at(offset):
        state.x.array[:] = base_state + offset * direction.x.array
        return assembled_residual(residual_form)

    central_difference = (residual_at(step) - residual_at(-step)) / (2.0 * step)
    relative_difference = (central_difference - jacobian_times_direction).norm() / jacobian_times_direction.norm()

    # Taylor test: |R(s + h delta) - R(s) - h J delta| is O(h^2) only with the consistent Jacobian.
    residual_at_base = residual_at(0.0)
    remainders = []
    for taylor_step in (1e-2, 0.5e-2):
        remainder = residual_at(taylor_step) - residual_at_base
        remainder.axpy(-taylor_step, jacobian_times_direction)
        remainders.append(remainder.norm())
    state.x.array[:] = base_state
    return relative_difference, remainders


def test_solid_jacobian_matches_finite_differences():
    msh = mesh.create_unit_square(comm, 6, 6, mesh.CellType.triangle)
    material = materials.SaintVenantKirchhoff(
        lame_lambda=fem.Constant(msh, PETSc.ScalarType(LAME_LAMBDA)),
        shear_modulus=fem.Constant(msh, PETSc.ScalarType(SHEAR_MODULUS)))
    V = fem.functionspace(msh, ("Lagrange", 2, (2,)))
    d = fem.Function(V)
    # A state of large deformation (grad d ~ 0.5) where P is far from linear in grad d.
    d.interpolate(lambda x: np.vstack((0.3 * np.sin(2.0 * x[0] + x[1]), 0.4 * x[0] * x[1] ** 2)))
    rho = fem.Constant(msh, PETSc.ScalarType(2.0))
    acceleration = ufl.as_vector((1.0, -0.5)) * d[0]  # a d-dependent inertia term, linearised as well
    residual = solid.solid_residual(d, ufl.TestFunction(V), material, rho, ufl.dx, acceleration=acceleration)
    relative_difference, remainders = check_jacobian_against_finite_differences(residual, d, step=1e-7)
    assert relative_difference < 1e-6, relative_difference
    # Halving h divides a second-order remainder by 4 (3.5 leaves room for the O(h^3) part, a first-order one gives 2).
    assert remainders[0] / remainders[1] > 3.5, remainders


def test_navier_stokes_jacobian_matches_finite_differences():
    msh, w, (u, p), (v, q) = smooth_fluid_state(6)
    rho = fem.Constant(msh, PETSc.ScalarType(1.3))
    mu = fem.Constant(msh, PETSc.ScalarType(0.1))
    residual = (fluid.momentum_residual(u, p, v, rho, mu, ufl.dx, velocity_rate=2.0 * u)
                + fluid.continuity_residual(u, q, ufl.dx))
    relative_difference, remainders = check_jacobian_against_finite_differences(residual, w, step=1e-7)
    assert relative_difference < 1e-6, relative_difference
    assert remainders[0] / remainders[1] > 3.5, remainders


def test_streamline_diffusion_acts_along_the_flow_only():
    """For u = (x, -y): (u.grad)u = (x, y), so int rho d h/(2|u|) |(u.grad)u|^2 = rho d h/2 int sqrt(x^2+y^2)
    over the unit square (= rho d h/2 (sqrt 2 + asinh 1)/3); a flow along its own streamlines without
    change (u = (1, 0)) gets no diffusion at all."""
    n = 8
    msh = mesh.create_unit_square(comm, n, n, diagonal=mesh.DiagonalType.crossed)
    V = fem.functionspace(msh, ("Lagrange", 2, (2,)))
    u = fem.Function(V)
    u.interpolate(lambda x: np.vstack((x[0], -x[1])))
    rho, tuning = 2.0, 0.25
    h = ufl.CellDiameter(msh)
    dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": 8})
    form = fluid.streamline_diffusion(u, u, rho, u, h, tuning, dx)
    value = comm.allreduce(fem.assemble_scalar(fem.form(form)), op=MPI.SUM)
    cell_size = 1.0 / n  # crossed diagonals: every triangle's longest edge (its CellDiameter) is a cell side
    exact = rho * tuning * cell_size / 2.0 * (math.sqrt(2.0) + math.asinh(1.0)) / 3.0
    assert value == pytest.approx(exact, rel=2e-3)  # the quadrature of sqrt near the corner (0, 0)
    u.interpolate(lambda x: np.vstack((np.ones_like(x[0]), np.zeros_like(x[0]))))
    assert abs(comm.allreduce(fem.assemble_scalar(fem.form(form)), op=MPI.SUM)) < 1e-14


def test_postprocessing_stress_strain_and_vorticity_match_hand_values():
    """Homogeneous stretch F = diag(1.1, 1): E_x = 0.105, sigma from S = lambda tr E I + 2 mu E pushed
    forward (J = 1.1), sigma_z = lambda tr E / J, von Mises of the 3D state; rigid rotation u = (-y, x):
    vorticity 2; cell Reynolds number rho |u| h / mu."""
    from mitral_fsi.forms import postprocessing
    msh = mesh.create_unit_square(comm, 2, 2)
    V = fem.functionspace(msh, ("Lagrange", 1, (2,)))
    d = fem.Function(V)
    d.interpolate(lambda x: np.vstack((0.1 * x[0], 0.0 * x[1])))
    lam_, mu_ = 3.0, 2.0
    law = materials.SaintVenantKirchhoff(fem.Constant(msh, lam_), fem.Constant(msh, mu_))
    mean = lambda expr: comm.allreduce(fem.assemble_scalar(fem.form(expr * ufl.dx(domain=msh))), op=MPI.SUM)  # noqa: E731
    Ex = 0.5 * (1.1**2 - 1.0)
    Sx, Sy, Sz = lam_ * Ex + 2 * mu_ * Ex, lam_ * Ex, lam_ * Ex
    sx, sy, sz = 1.1**2 * Sx / 1.1, Sy / 1.1, Sz / 1.1
    vm = math.sqrt(0.5 * ((sx - sy) ** 2 + (sy - sz) ** 2 + (sz - sx) ** 2))
    measures = postprocessing.solid_stress_measures(d, law)
    for name, exact in (("sigma_x", sx), ("sigma_y", sy), ("sigma_z", sz), ("sigma_xy", 0.0), ("von_mises", vm)):
        assert mean(measures[name]) == pytest.approx(exact, rel=1e-12, abs=1e-14), name
    strains = postprocessing.green_strain_components(d)
    assert mean(strains["eps_x"]) == pytest.approx(Ex, rel=1e-12)
    assert abs(mean(strains["eps_y"])) < 1e-14 and abs(mean(strains["eps_xy"])) < 1e-14
    u = fem.Function(V)
    u.interpolate(lambda x: np.vstack((-x[1], x[0])))
    assert mean(postprocessing.vorticity(u)) == pytest.approx(2.0, rel=1e-12)
    re = postprocessing.cell_reynolds_number(fem.Constant(msh, np.array([3.0, 4.0])), 2.0, 0.5, 0.1)
    assert mean(re) == pytest.approx(2.0 * 5.0 * 0.1 / 0.5, rel=1e-12)


def test_backflow_stabilization_acts_only_where_fluid_enters():
    """On the right edge of the unit square (n = (1, 0)): u = (-2, 0) enters, the term is
    -beta rho (u.n) |u|^2 = beta rho 8 per unit length; u = (2, 0) leaves and gets nothing."""
    msh = mesh.create_unit_square(comm, 4, 4)
    right = mesh.locate_entities_boundary(msh, 1, lambda x: np.isclose(x[0], 1.0))
    tags = mesh.meshtags(msh, 1, right, np.full(len(right), 1, dtype=np.int32))
    ds = ufl.Measure("ds", domain=msh, subdomain_data=tags)(1)
    n = ufl.FacetNormal(msh)
    for speed, expected in ((-2.0, 0.5 * 3.0 * 8.0), (2.0, 0.0)):
        u = fem.Constant(msh, np.array([speed, 0.0]))
        value = comm.allreduce(fem.assemble_scalar(fem.form(fluid.backflow_stabilization(u, u, 3.0, n, ds, beta=0.5))),
                               op=MPI.SUM)
        assert value == pytest.approx(expected, rel=1e-12, abs=1e-14)
