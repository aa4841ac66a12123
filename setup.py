"""Build of the optional compiled kernels (metadata lives in pyproject.toml).

``primitives._kernels`` (elementwise versions of the disk locus's inner loops)
and ``primitives._lp_kernel`` (the five-row simplex of ``primitives.lp_small``)
are Cython extensions; every caller falls back to the Python reference when they
are not built (``SENSORLESS_NO_EXT=1`` skips the build, e.g. without a C compiler).
"""
import os

from setuptools import Extension, setup

ext_modules = []
if not os.environ.get("SENSORLESS_NO_EXT"):
    from Cython.Build import cythonize

    ext_modules = cythonize([Extension(f"primitives.{name}", [f"primitives/{name}.pyx"], extra_compile_args=["-O3", "-fno-math-errno"])
                             for name in ("_kernels", "_lp_kernel")],
                            compiler_directives={"language_level": 3}, quiet=True)

setup(ext_modules=ext_modules)
