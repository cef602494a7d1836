# The pinned environment of bin/setup-env in an image: the same script builds the same .venv from the same
# requirements.lock, so the image and a developer machine run identical stacks.
#   docker build -t mitral-fsi .
#   docker run --rm -v "$PWD/results:/app/results" mitral-fsi run configs/turek_hron_cfd1.yaml
#   docker run --rm --entrypoint bin/test mitral-fsi
FROM python:3.12-slim

# gmsh's wheel links X/GL libraries even when it never opens a window; vtk renders off-screen through EGL.
RUN apt-get update && apt-get install -y --no-install-recommends \
        libglu1-mesa libgl1 libegl1 libxrender1 libxcursor1 libxft2 libxinerama1 libxext6 libx11-6 \
    && rm -rf /var/lib/apt/lists/*

WORKDIR /app
COPY pyproject.toml requirements.lock README.md ./
COPY bin ./bin
COPY mitral_fsi ./mitral_fsi
COPY forms ./forms
COPY meshes ./meshes
RUN PYTHON=python3.12 bin/setup-env
COPY configs ./configs
COPY tests ./tests
COPY benchmarks ./benchmarks

ENV PATH=/app/.venv/bin:$PATH
ENTRYPOINT ["mitral-fsi"]
CMD ["--help"]
