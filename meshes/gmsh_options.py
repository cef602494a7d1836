"""gmsh options every builder sets, so a mesh depends only on the builder and its parameters."""
import gmsh


def set_deterministic_mesh_options(smoothing_steps: int | None = None) -> None:
    """Set explicitly what fixes a 2D mesh, so neither a caller's settings nor a newer gmsh's defaults change
    it: one thread (the 2D mesher's result then does not depend on scheduling), Frontal-Delaunay, a fixed
    random seed, linear triangles, and sizes from the builder's background field only (no point sizes, no
    curvature sizes, no interpolation of boundary sizes into the interior)."""
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("General.NumThreads", 1)
    gmsh.option.setNumber("Mesh.MaxNumThreads2D", 1)
    gmsh.option.setNumber("Mesh.Algorithm", 6)  # Frontal-Delaunay
    gmsh.option.setNumber("Mesh.RandomSeed", 1)
    gmsh.option.setNumber("Mesh.ElementOrder", 1)
    gmsh.option.setNumber("Mesh.RecombineAll", 0)
    if smoothing_steps is not None:
        gmsh.option.setNumber("Mesh.Smoothing", smoothing_steps)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
