"""Build delcheck's optional C extension, delcheck._core.

Everything else is in pyproject.toml. The extension is optional: when it
cannot be compiled (no C compiler, no numpy headers), the build says so and
the install goes on without it; delcheck then runs its numpy paths (the
report names the engine: "numpy").
"""

import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext


class OptionalBuildExt(build_ext):
    """build_ext that warns instead of failing when the extension does not compile."""

    def run(self):
        try:
            import numpy

            for ext in self.extensions:
                ext.include_dirs.append(numpy.get_include())
            super().run()
        except Exception as exc:  # noqa: BLE001 - any failure means: install without it
            self._skip(exc)

    def build_extension(self, ext):
        try:
            super().build_extension(ext)
        except Exception as exc:  # noqa: BLE001
            self._skip(exc)

    @staticmethod
    def _skip(exc):
        print(f"delcheck: the C extension was not built ({exc}); the numpy engine will run", file=sys.stderr)


# No floating-point contraction: the exact stage's error-free transformations
# need every product and sum rounded on its own (MSVC does not contract by default).
flags = [] if sys.platform == "win32" else ["-O3", "-ffp-contract=off", "-fno-fast-math", "-std=c99"]

setup(
    ext_modules=[
        Extension(
            "delcheck._core",
            ["src/delcheck/_core.c"],
            depends=["src/delcheck/_core_build.h"],
            extra_compile_args=flags,
            optional=True,
        )
    ],
    cmdclass={"build_ext": OptionalBuildExt},
)
