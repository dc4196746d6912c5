"""Loading emuscl's compiled kernels from Numba's cache without loading Numba's CPU target.

Before Numba loads a kernel from its on-disk cache it refreshes its CPU target: it
imports and installs every typing and lowering registry it has (strings, arrays, random
numbers, typed containers, ``np.linalg`` with ``scipy.linalg`` for a BLAS ...), which
costs more than loading all the kernels an ``emuscl`` command uses. A cached kernel is
machine code and needs none of that, only Numba's runtime (NRT, for the kernels that
allocate arrays). A kernel that has to be compiled (not in the cache, or stale) is
compiled as usual: Numba's compiler refreshes the target itself first.

Each cached kernel (``njit`` with ``cache=True``) also checks, when it is decorated,
that its cache directory is writable, by creating and deleting a temporary file there: a
few hundred times for the same few directories when an ``emuscl`` command imports its
kernel modules. Here each directory is checked once per process.

Before the first call of each kernel Numba's dispatcher also initialises its extensions:
it scans the entry points of every installed distribution for ``numba_extensions``,
once per process. A cached kernel needs no extension; Numba's compiler initialises them
itself when it refreshes the target, before any kernel is compiled
(``CPUContext.load_additional_registries``). Here the dispatcher leaves that to the
compiler.

A cached library holds the kernel's object code and, for linking it into a kernel
compiled later, its LLVM bitcode. Numba parses the bitcode when it loads the library (the
largest part of a cached load: about half of ``emuscl riemann``'s), only to read the names
of the symbols it defines. Here those names come from the object code's ELF symbol table
(:func:`symbol_table`: the same names), and the bitcode is parsed when a kernel
compiled later links the library. The same table tells whether the kernel calls Numba's
runtime (NRT, whose functions are compiled once per process when it is initialised): the
runtime is initialised before the first kernel that does, not before every cached load
(``emuscl riemann`` runs none that does). Object code in another format loads as before.

The ``emuscl`` command asks for all four (:func:`load_cached_kernels_only`) for the
subcommands that run only emuscl's kernels, before it imports them; the library never
does, as it changes how every cached kernel of the process loads.
"""

from __future__ import annotations

import struct

#: The private methods of ``numba.core.caching.Cache`` that the cached load relies on.
_CACHE_METHODS = ("load_overload", "_load_overload", "_guard_against_spurious_io_errors")


#: The target context of the cached load in progress (for the runtime's initialisation).
_loading_context = None


def _load_overload(self, sig, target_context):
    """``numba.core.caching.Cache.load_overload`` without the target's refresh (the
    runtime is initialised by :func:`_unserialize` for a kernel that calls it)."""
    global _loading_context
    _loading_context = target_context
    try:
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)
    finally:
        _loading_context = None


def _load_overload_with_runtime(self, sig, target_context):
    """``numba.core.caching.Cache.load_overload`` without the target's refresh, the
    runtime initialised first (Numba's code library as it loads)."""
    _initialize_runtime(target_context)
    with self._guard_against_spurious_io_errors():
        return self._load_overload(sig, target_context)


def _initialize_runtime(context=None) -> None:
    """Initialise Numba's runtime (NRT) with the target of the load in progress (else the
    CPU target), as Numba's refresh of the target would have."""
    from numba.core.runtime import rtsys

    context = context or _loading_context
    if context is None:
        from numba.core.registry import cpu_target

        context = cpu_target.target_context
    rtsys.initialize(context)


#: The dispatcher's method that initialises Numba's extensions before a kernel's first call.
_EXTENSION_HOOK = "_compilation_chain_init_hook"

#: The cache directories found writable in this process.
_writable_cache_paths: set[str] = set()
#: Numba's own ``_CacheLocator.ensure_cache_path``, once replaced.
_numba_ensure_cache_path = None


def _ensure_cache_path_once(self):
    """``numba.core.caching._CacheLocator.ensure_cache_path``, once per directory."""
    path = self.get_cache_path()
    if path not in _writable_cache_paths:
        _numba_ensure_cache_path(self)
        _writable_cache_paths.add(path)


def _extensions_left_to_the_compiler(self):
    """``numba.core.dispatcher._DispatcherBase._compilation_chain_init_hook`` that leaves
    the extensions' initialisation to the compiler's refresh of the target."""


#: ELF's identification bytes of a 64-bit little-endian object file (Numba's object code
#: on Linux x86-64 and AArch64).
_ELF64_LE = b"\x7fELF\x02\x01"
_SECTION_TABLE_AT = struct.Struct("<Q")  # e_shoff
_SECTION_TABLE_AT_OFFSET = 0x28
_SECTION_COUNTS = struct.Struct("<HH")  # e_shentsize, e_shnum
_SECTION_COUNTS_OFFSET = 0x3A
#: sh_name, sh_type, sh_flags, sh_addr, sh_offset, sh_size, sh_link, sh_info,
#: sh_addralign, sh_entsize
_SECTION_HEADER = struct.Struct("<IIQQQQIIQQ")
_SHT_SYMTAB = 2
#: st_name, st_info, st_other, st_shndx, st_value, st_size
_SYMBOL = struct.Struct("<IBBHQQ")
_SHN_UNDEF = 0
#: Symbol types that name no function or data: a section, the source file.
_STT_NOT_VALUES = (3, 4)
_STT_MASK = 0xF


#: The prefixes of the names Numba's runtime (NRT) defines: its C functions (``NRT_``
#: and ``_nrt_``) and the module it compiles when initialised (``NRT_``, ``nrt_``).
_RUNTIME_PREFIXES = ("NRT_", "nrt_", "_nrt_")


def symbol_table(object_code: bytes) -> tuple[set[str], set[str]] | None:
    """(the names of the functions and data an ELF64 little-endian object file defines,
    local ones included; the names it uses without defining them), or None for object
    code in another format.

    For Numba's object code the defined names are the ones Numba reads from the library's
    LLVM module: its functions and global variables that are not declarations."""
    if not object_code.startswith(_ELF64_LE):
        return None
    (table,) = _SECTION_TABLE_AT.unpack_from(object_code, _SECTION_TABLE_AT_OFFSET)
    entry, count = _SECTION_COUNTS.unpack_from(object_code, _SECTION_COUNTS_OFFSET)
    sections = [_SECTION_HEADER.unpack_from(object_code, table + k * entry)
                for k in range(count)]
    defined, undefined = set(), set()
    for section in sections:
        if section[1] != _SHT_SYMTAB:
            continue
        strings = sections[section[6]][4]
        start, size = section[4], section[5]
        for name_at, info, _, index, _, _ in _SYMBOL.iter_unpack(
                object_code[start:start + size]):
            if name_at == 0 or info & _STT_MASK in _STT_NOT_VALUES:
                continue
            first = strings + name_at
            name = object_code[first:object_code.index(b"\0", first)].decode()
            (undefined if index == _SHN_UNDEF else defined).add(name)
    return defined, undefined


#: Numba's own ``CPUCodeLibrary._unserialize`` and ``_get_module_for_linking``, once
#: replaced.
_numba_unserialize = None
_numba_module_for_linking = None
#: What the replacements rely on in ``numba.core.codegen.CPUCodeLibrary``.
_LIBRARY_METHODS = ("_unserialize", "_get_module_for_linking", "enable_object_caching",
                    "_set_compiled_object", "_finalize_final_module")


def _unserialize(cls, codegen, state):
    """``CPUCodeLibrary._unserialize`` of a library cached as object code without
    parsing its bitcode: the symbols it defines are read from the object code, and
    Numba's runtime is initialised first if the code uses it."""
    name, kind, data = state
    table = symbol_table(data[0]) if kind == "object" else None
    engine = codegen._engine
    if table is None or not hasattr(engine, "_defined_symbols"):
        _initialize_runtime()
        return _numba_unserialize(cls, codegen, state)
    symbols, used = table
    if any(symbol.startswith(_RUNTIME_PREFIXES) for symbol in used):
        _initialize_runtime()
    object_code, shared_bitcode = data
    library = codegen.create_library(name)
    library.enable_object_caching()
    library._set_compiled_object(object_code)
    library._unparsed_bitcode = shared_bitcode
    library._finalize_final_module()
    engine._defined_symbols |= symbols
    return library


def _module_for_linking(self):
    """``CPUCodeLibrary._get_module_for_linking``, parsing a cached library's bitcode
    the first time a kernel compiled later links it."""
    bitcode = self.__dict__.pop("_unparsed_bitcode", None)
    if bitcode is not None and self._shared_module is None:
        from llvmlite import binding

        self._shared_module = binding.parse_bitcode(bitcode)
    return _numba_module_for_linking(self)


def _load_libraries_without_bitcode() -> bool:
    """Install :func:`_unserialize` and :func:`_module_for_linking`; False, changing
    nothing, when Numba's code library lacks what they rely on."""
    global _numba_unserialize, _numba_module_for_linking
    from numba.core import codegen

    library = codegen.CPUCodeLibrary
    if not all(hasattr(library, name) for name in _LIBRARY_METHODS):
        return False
    if _numba_unserialize is None:
        _numba_unserialize = library.__dict__["_unserialize"].__func__
        _numba_module_for_linking = library._get_module_for_linking
    library._unserialize = classmethod(_unserialize)
    library._get_module_for_linking = _module_for_linking
    return True


def load_cached_kernels_only() -> bool:
    """Have Numba load every cached kernel of this process without refreshing its CPU
    target, without parsing its bitcode and (for a kernel that does not call it) without
    initialising its runtime, check each cache directory once, and
    initialise Numba's extensions only to compile a kernel. Returns False, changing
    nothing, when Numba's cache does not have the methods this relies on
    (:data:`_CACHE_METHODS`); the caller then loads the target as before
    (:func:`emuscl.jit.load_target_without_blas`).
    """
    global _numba_ensure_cache_path
    from numba.core import caching

    if not all(hasattr(caching.Cache, name) for name in _CACHE_METHODS):
        return False
    from numba.core import dispatcher

    caching.Cache.load_overload = (_load_overload if _load_libraries_without_bitcode()
                                   else _load_overload_with_runtime)
    if hasattr(dispatcher._DispatcherBase, _EXTENSION_HOOK):
        setattr(dispatcher._DispatcherBase, _EXTENSION_HOOK, _extensions_left_to_the_compiler)
    locator = getattr(caching, "_CacheLocator", None)
    ensure = getattr(locator, "ensure_cache_path", None)
    if ensure is not None and ensure is not _ensure_cache_path_once:
        _numba_ensure_cache_path = ensure
        locator.ensure_cache_path = _ensure_cache_path_once
    return True
