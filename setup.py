"""Build of the optional compiled kernels (metadata lives in pyproject.toml).

``primitives._kernels`` is a Cython extension with elementwise versions of the
disk locus's inner loops; every caller falls back to the numpy reference when it
is not built (``SENSORLESS_NO_EXT=1`` skips the build, e.g. without a C compiler).
"""
import os

from setuptools import Extension, setup

ext_modules = []
if not os.environ.get("SENSORLESS_NO_EXT"):
    from Cython.Build import cythonize

    ext_modules = cythonize([Extension("primitives._kernels", ["primitives/_kernels.pyx"],
                                       extra_compile_args=["-O3"])],
                            compiler_directives={"language_level": 3}, quiet=True)

setup(ext_modules=ext_modules)
