"""Builds the rbplan Python package; the settings are in pyproject.toml.

What is here is what pyproject.toml cannot say: the version comes from the
top-level CMakeLists.txt (the project's one source of it), and the rbplan.v1
message and service stubs are generated into the package while it is built,
by protoc and grpc_python_plugin (Debian's protobuf-compiler and
protobuf-compiler-grpc), from the .proto files of the repository
(RBPLAN_PROTO_DIR overrides where they are). The build's scratch folder is a
temporary one, so that `pip install client/python` leaves the checkout as it
was.
"""

import atexit
import glob
import os
import re
import shutil
import subprocess
import tempfile

from setuptools import setup
from setuptools.command.build import build
from setuptools.command.build_py import build_py
from setuptools.command.egg_info import egg_info

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def project_version() -> str:
    with open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8") as cmake:
        match = re.search(r"project\(\s*rbplan\s+VERSION\s+([0-9]+\.[0-9]+\.[0-9]+)", cmake.read())
    if not match:
        raise RuntimeError(f"no project(rbplan VERSION x.y.z) in {ROOT}/CMakeLists.txt")
    return match.group(1)


def tool(name: str) -> str:
    path = shutil.which(name)
    if not path:
        raise RuntimeError(f"{name} not found: install Debian's protobuf-compiler and "
                           "protobuf-compiler-grpc (scripts/install-deps.sh)")
    return path


def generate_stubs(package_dir: str, version: str) -> None:
    """rbplan.v1 and the vendored grpc.health.v1 stubs into package_dir (rbplan/)."""
    proto_dir = os.environ.get("RBPLAN_PROTO_DIR") or os.path.join(ROOT, "proto")
    protoc, plugin = tool("protoc"), tool("grpc_python_plugin")
    out = os.path.dirname(package_dir)
    grpc_args = [f"--grpc_python_out={out}", f"--plugin=protoc-gen-grpc_python={plugin}"]
    protos = sorted(os.path.relpath(p, proto_dir)
                    for p in glob.glob(os.path.join(proto_dir, "rbplan", "v1", "*.proto")))
    if not protos:
        raise RuntimeError(f"no rbplan/v1/*.proto under {proto_dir} (set RBPLAN_PROTO_DIR)")
    subprocess.run([protoc, f"-I{proto_dir}", f"--python_out={out}", *grpc_args, *protos],
                   check=True)
    # grpc.health.v1 (no Debian package has its Python stubs) as
    # rbplan._grpc_health.v1: generated under a path of our package so that it
    # cannot clash with an installed grpcio-health-checking; the proto package
    # and so the wire names stay grpc.health.v1.
    with tempfile.TemporaryDirectory() as staging:
        health_dir = os.path.join(staging, "rbplan", "_grpc_health", "v1")
        os.makedirs(health_dir)
        shutil.copy(os.path.join(proto_dir, "grpc", "health", "v1", "health.proto"), health_dir)
        subprocess.run([protoc, f"-I{staging}", f"--python_out={out}", *grpc_args,
                        "rbplan/_grpc_health/v1/health.proto"], check=True)
    for folder in ("v1", "_grpc_health", os.path.join("_grpc_health", "v1")):
        open(os.path.join(package_dir, folder, "__init__.py"), "a", encoding="utf-8").close()
    with open(os.path.join(package_dir, "_version.py"), "w", encoding="utf-8") as f:
        f.write(f'"""The project version this package was built at."""\n\n__version__ = "{version}"\n')


def scratch_folder(prefix: str) -> str:
    """A temporary folder, removed when the build's process ends."""
    folder = tempfile.mkdtemp(prefix=prefix)
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    return folder


class BuildPyWithStubs(build_py):
    def run(self):
        super().run()
        generate_stubs(os.path.join(self.build_lib, "rbplan"), self.distribution.get_version())


class BuildOutOfTree(build):
    def initialize_options(self):
        super().initialize_options()
        self.build_base = scratch_folder("rbplan-python-build-")


class EggInfoOutOfTree(egg_info):
    def initialize_options(self):
        super().initialize_options()
        self.egg_base = scratch_folder("rbplan-python-egg-info-")


setup(version=project_version(),
      cmdclass={"build_py": BuildPyWithStubs, "build": BuildOutOfTree,
                "egg_info": EggInfoOutOfTree})
