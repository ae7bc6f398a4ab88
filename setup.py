"""The build step of pyproject.toml: the extension tava._tava, built by CMake (python/CMakeLists.txt) for the
interpreter running pip, from the libraries core, study, stats and sim only (-DTAVA_SERVER=OFF), in
build/pip (the source tree's build folders stay as they are)."""

import os
import subprocess
import sys
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))
os.makedirs(os.path.join(ROOT, "build", "pip"), exist_ok=True)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        out_dir = os.path.dirname(os.path.abspath(self.get_ext_fullpath(ext.name)))
        build_dir = os.path.join(ROOT, "build", "pip", f"cmake-{sys.implementation.cache_tag}")
        configure = [
            "cmake", "-S", ROOT, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release",
            "-DTAVA_SERVER=OFF", "-DTAVA_TESTS=OFF", "-DTAVA_BUILD_BENCH=OFF", "-DTAVA_PYTHON=ON",
            f"-DPython3_EXECUTABLE={sys.executable}",
        ]
        subprocess.run(configure, check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", "2")
        subprocess.run(["cmake", "--build", build_dir, "--target", "_tava", "-j", jobs], check=True)
        built = os.path.join(build_dir, "python", "tava")
        os.makedirs(out_dir, exist_ok=True)
        name = "_tava" + sysconfig.get_config_var("EXT_SUFFIX")
        for file in (name, "_build.py"):
            self.copy_file(os.path.join(built, file), os.path.join(out_dir, file))


setup(
    ext_modules=[Extension("tava._tava", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": os.path.join("build", "pip")},
             "egg_info": {"egg_base": os.path.join("build", "pip")}},
)
