"""Build of the optional compiled kernels (metadata lives in pyproject.toml).

``primitives.mechanics._kernels`` (elementwise versions of the disk locus's inner
loops), ``primitives.lp._tableau`` (the five-row simplex of ``primitives.lp.small``) and
``simulator._quasistatic`` (the simulator's per-world instantaneous solve) are Cython extensions; every caller falls back to the Python reference when they
are not built (``SENSORLESS_NO_EXT=1`` skips the build, e.g. without a C compiler).
"""
import os

from setuptools import Extension, setup

ext_modules = []
if not os.environ.get("SENSORLESS_NO_EXT"):
    from Cython.Build import cythonize

    ext_modules = cythonize([Extension(name, [name.replace(".", "/") + ".pyx"], extra_compile_args=["-O3", "-fno-math-errno"])
                             for name in ("primitives.mechanics._kernels", "primitives.lp._tableau",
                                          "simulator._quasistatic")],
                            compiler_directives={"language_level": 3}, quiet=True, nthreads=os.cpu_count() or 1)

# the extensions compile side by side (build_ext --parallel), one per core
setup(ext_modules=ext_modules, options={"build_ext": {"parallel": os.cpu_count() or 1}})
