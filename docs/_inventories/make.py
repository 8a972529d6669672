"""Write the intersphinx inventories that the documentation links to, for an offline build.

The documentation is built where only the package registries can be reached, so
intersphinx cannot download ``objects.inv`` from numpy.org and the other sites. This
script writes small inventories (Sphinx's version 2 format) naming just the objects that
vibstab's documentation refers to, with the addresses those projects' own sites use.
Run it after adding a cross-reference to an object not listed here::

    python docs/_inventories/make.py
"""

from __future__ import annotations

import zlib
from pathlib import Path

HERE = Path(__file__).parent

#: project -> (name of the inventory file, {(domain:role, name): relative URI}).
INVENTORIES: dict[str, tuple[str, str, dict[tuple[str, str], str]]] = {
    "python": (
        "Python",
        "3",
        {
            ("py:exception", "OSError"): "library/exceptions.html#OSError",
            ("py:exception", "ValueError"): "library/exceptions.html#ValueError",
            ("py:exception", "TypeError"): "library/exceptions.html#TypeError",
            ("py:exception", "ModuleNotFoundError"): "library/exceptions.html#ModuleNotFoundError",
            ("py:exception", "FileNotFoundError"): "library/exceptions.html#FileNotFoundError",
            ("py:exception", "TimeoutError"): "library/exceptions.html#TimeoutError",
            ("py:exception", "Exception"): "library/exceptions.html#Exception",
            ("py:class", "float"): "library/functions.html#float",
            ("py:class", "int"): "library/functions.html#int",
            ("py:class", "str"): "library/stdtypes.html#str",
            ("py:class", "bool"): "library/functions.html#bool",
            ("py:class", "complex"): "library/functions.html#complex",
            ("py:class", "dict"): "library/stdtypes.html#dict",
            ("py:class", "list"): "library/stdtypes.html#list",
            ("py:class", "tuple"): "library/stdtypes.html#tuple",
            ("py:class", "pathlib.Path"): "library/pathlib.html#pathlib.Path",
            ("py:function", "tomllib.loads"): "library/tomllib.html#tomllib.loads",
            ("py:function", "json.dumps"): "library/json.html#json.dumps",
            ("py:module", "argparse"): "library/argparse.html#module-argparse",
            ("py:module", "tomllib"): "library/tomllib.html#module-tomllib",
        },
    ),
    "numpy": (
        "NumPy",
        "2",
        {
            ("py:class", "numpy.ndarray"): "reference/generated/numpy.ndarray.html#numpy.ndarray",
            ("py:function", "numpy.roots"): "reference/generated/numpy.roots.html#numpy.roots",
            ("py:function", "numpy.geomspace"): "reference/generated/numpy.geomspace.html#numpy.geomspace",
            ("py:function", "numpy.broadcast_arrays"): (
                "reference/generated/numpy.broadcast_arrays.html#numpy.broadcast_arrays"
            ),
            ("py:class", "numpy.random.Generator"): (
                "reference/random/generator.html#numpy.random.Generator"
            ),
            ("py:data", "numpy.typing.NDArray"): "reference/typing.html#numpy.typing.NDArray",
        },
    ),
    "scipy": (
        "SciPy",
        "1",
        {
            ("py:function", "scipy.optimize.least_squares"): (
                "reference/generated/scipy.optimize.least_squares.html#scipy.optimize.least_squares"
            ),
            ("py:function", "scipy.optimize.brentq"): (
                "reference/generated/scipy.optimize.brentq.html#scipy.optimize.brentq"
            ),
            ("py:function", "scipy.optimize.minimize_scalar"): (
                "reference/generated/scipy.optimize.minimize_scalar.html"
                "#scipy.optimize.minimize_scalar"
            ),
            ("py:function", "scipy.linalg.expm"): (
                "reference/generated/scipy.linalg.expm.html#scipy.linalg.expm"
            ),
            ("py:function", "scipy.linalg.solve_continuous_lyapunov"): (
                "reference/generated/scipy.linalg.solve_continuous_lyapunov.html"
                "#scipy.linalg.solve_continuous_lyapunov"
            ),
            ("py:function", "scipy.integrate.quad"): (
                "reference/generated/scipy.integrate.quad.html#scipy.integrate.quad"
            ),
            ("py:function", "scipy.special.lambertw"): (
                "reference/generated/scipy.special.lambertw.html#scipy.special.lambertw"
            ),
            ("py:class", "scipy.signal.lti"): (
                "reference/generated/scipy.signal.lti.html#scipy.signal.lti"
            ),
            ("py:class", "scipy.signal.TransferFunction"): (
                "reference/generated/scipy.signal.TransferFunction.html"
                "#scipy.signal.TransferFunction"
            ),
        },
    ),
    "matplotlib": (
        "Matplotlib",
        "3",
        {
            ("py:class", "matplotlib.axes.Axes"): "api/_as_gen/matplotlib.axes.Axes.html",
            ("py:class", "matplotlib.figure.Figure"): (
                "api/_as_gen/matplotlib.figure.Figure.html#matplotlib.figure.Figure"
            ),
        },
    ),
    "xarray": (
        "xarray",
        "2024",
        {
            ("py:class", "xarray.Dataset"): (
                "generated/xarray.Dataset.html#xarray.Dataset"
            ),
            ("py:class", "xarray.DataArray"): (
                "generated/xarray.DataArray.html#xarray.DataArray"
            ),
        },
    ),
    "control": (
        "python-control",
        "0.10",
        {
            ("py:class", "control.TransferFunction"): (
                "generated/control.TransferFunction.html#control.TransferFunction"
            ),
            ("py:class", "control.FrequencyResponseData"): (
                "generated/control.FrequencyResponseData.html#control.FrequencyResponseData"
            ),
            ("py:function", "control.stability_margins"): (
                "generated/control.stability_margins.html#control.stability_margins"
            ),
            ("py:function", "control.nyquist_response"): (
                "generated/control.nyquist_response.html#control.nyquist_response"
            ),
            ("py:function", "control.pade"): "generated/control.pade.html#control.pade",
        },
    ),
}


def write(key: str) -> Path:
    """Write the inventory of one project and return its path."""
    project, version, entries = INVENTORIES[key]
    header = (
        "# Sphinx inventory version 2\n"
        f"# Project: {project}\n"
        f"# Version: {version}\n"
        "# The remainder of this file is compressed using zlib.\n"
    )
    body = "".join(
        f"{name} {role} 1 {uri} -\n" for (role, name), uri in sorted(entries.items())
    )
    path = HERE / f"{key}.inv"
    path.write_bytes(header.encode() + zlib.compress(body.encode()))
    return path


if __name__ == "__main__":
    for key in INVENTORIES:
        print(write(key))
