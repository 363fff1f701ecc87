"""Helpers shared by the psmesh export checks (run by tests/export_python.rs)."""
import importlib
import sys


def require(module):
    """Imports a package or exits with status 3 naming it: the Rust test then fails."""
    try:
        return importlib.import_module(module)
    except Exception as error:  # ImportError, or OSError for a missing shared library
        package = {"flopy": "flopy", "meshio": "meshio", "gmsh": "gmsh", "numpy": "numpy"}.get(module, module)
        print(
            f"MISSING: the Python package '{package}' cannot be imported ({error}); "
            f"install it with `pip install {package}` (./run-tests.sh does)",
            file=sys.stderr,
        )
        sys.exit(3)


def fail(message):
    print(f"FAILED: {message}", file=sys.stderr)
    sys.exit(1)


def parse_domains(text):
    """'1:120,2:40' -> {1: 120, 2: 40}."""
    return {int(k): int(v) for k, v in (item.split(":") for item in text.split(",") if item)}
