"""Cached kernels load without Numba's parse of their bitcode (:mod:`emuscl.kernel_loading`).

The scripts run in a fresh interpreter each: :func:`load_cached_kernels_only` changes how
every cached kernel of its process loads.
"""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RIEMANN_DECK = ROOT / "examples" / "riemann_I.toml"

#: Loads cached kernels, counting the bitcode parses, then compiles a kernel that calls one.
LOAD_THEN_LINK = """
import sys
from emuscl import kernel_loading
assert kernel_loading.load_cached_kernels_only()
import llvmlite.binding as llvm
parsed = []
parse = llvm.parse_bitcode
llvm.parse_bitcode = lambda data: (parsed.append(len(data)), parse(data))[1]
from emuscl import materials
from emuscl.deck import load_deck
from emuscl.eos import curve_lagrangian_c2, curve_lagrangian_c2_elastic, minimum_pressure
from numba.core.runtime import rtsys
import numpy as np
problem = load_deck(sys.argv[1])
params = materials.pack(list(problem.materials.values()))
lowest = minimum_pressure(params, 0)
print(len(parsed), rtsys._init)
curve = (1.0e11, 4.0, 4.0e10, 1.2e-4)
delta = np.array([0.01, 0.02])
each = [curve_lagrangian_c2(*curve[:3], -1.0, 1.0, curve[3], d) for d in delta]
print(list(curve_lagrangian_c2_elastic(*curve, delta)) == each, rtsys._init)
import numba
twice = numba.njit(lambda params, row: 2.0 * minimum_pressure(params, row))
print(twice(params, 0) == 2.0 * lowest, len(parsed) > 0)
"""

#: The names the object code of a kernel compiled here defines, against Numba's reading of
#: its bitcode (what a cached load would otherwise parse).
SYMBOLS = """
import numba, numpy as np
from emuscl.kernel_loading import symbol_table
import llvmlite.binding as llvm
@numba.njit
def kernel(a):
    total = 0.0
    for x in a:
        total += np.sqrt(x)
    if total < 0.0:
        raise ValueError("negative")
    return np.ones(3) * total
kernel(np.ones(4))
library = kernel.overloads[kernel.signatures[0]].library
name, kind, (object_code, bitcode) = library.serialize_using_object_code()
module = llvm.parse_bitcode(bitcode)
numba_names = {value.name for values in (module.functions, module.global_variables)
               for value in values if not value.is_declaration}
names, used = symbol_table(object_code)
print(kind, names == numba_names, len(names) > 3, any(n.startswith("NRT_") for n in used),
      symbol_table(b"\\xcf\\xfa\\xed\\xfe" + object_code[4:]))
"""


def _python(script, *args):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    done = subprocess.run([sys.executable, "-W", "ignore", "-c", script, *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


def test_cached_kernels_load_without_parsing_their_bitcode_and_still_link():
    """No bitcode is parsed to load the deck's and the EOS's cached kernels, nor is
    Numba's runtime initialised for them; a cached kernel that allocates initialises it
    and gives the values of the kernel it calls; a kernel compiled afterwards that calls
    a cached one links it (its bitcode parsed then) and gives the cached kernel's value."""
    _python(LOAD_THEN_LINK, RIEMANN_DECK)  # a cold cache: compiled and stored here
    assert _python(LOAD_THEN_LINK, RIEMANN_DECK) == ["0", "False", "True", "True",
                                                     "True", "True"]


def test_object_code_defines_the_names_numba_reads_from_the_bitcode():
    """The symbol table of a kernel's object code: the names Numba reads from its bitcode,
    the runtime's functions among the names it uses; None for other formats."""
    assert _python(SYMBOLS) == ["object", "True", "True", "True", "None"]
