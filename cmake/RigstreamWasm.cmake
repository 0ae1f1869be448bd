# cmake/RigstreamWasm.cmake — the WebAssembly module of the npm package (Emscripten only).
#
# Included by CMakeLists.txt when EMSCRIPTEN, after rigstream_core and rigstream_simdjson exist.
# Every Emscripten flag of the build is here. The module exports the C ABI of
# include/rigstream/rigstream.h and nothing else (no embind, no filesystem, no eval). The build also
# makes rigstream_js_constants.js, the generator of the package's constants as a program for node:
#   node rigstream_js_constants.js [--dts]
#
# Two variants come from two build trees (tools/build-wasm.sh makes both):
#   -DRIGSTREAM_WASM_SIMD=ON   -> rigstream-simd.mjs + rigstream-simd.wasm   (-msimd128)
#   -DRIGSTREAM_WASM_SIMD=OFF  -> rigstream-scalar.mjs + rigstream-scalar.wasm
# The package picks one at load time with WebAssembly.validate on a SIMD probe.

option(RIGSTREAM_WASM_SIMD "Build the WebAssembly module with WASM SIMD (-msimd128)" ON)
# A profiling build (tools/build-wasm.sh --profiling): the same optimised code with a names
# section, so that node --cpu-prof and browser profilers show C++ function names.
option(RIGSTREAM_WASM_PROFILING "Keep function names in the module (--profiling-funcs)" OFF)

if(RIGSTREAM_WASM_SIMD)
  set(RIGSTREAM_WASM_VARIANT simd)
  set(RIGSTREAM_WASM_ISA_FLAGS -msimd128)
else()
  set(RIGSTREAM_WASM_VARIANT scalar)
  set(RIGSTREAM_WASM_ISA_FLAGS)
endif()

# Code generation of everything linked into the module: no exceptions or RTTI (smaller, and the
# core never throws), the SIMD ISA when asked.
set(RIGSTREAM_WASM_COMPILE_FLAGS -fno-exceptions -fno-rtti ${RIGSTREAM_WASM_ISA_FLAGS})
foreach(lib rigstream_core rigstream_simdjson)
  target_compile_options(${lib} PRIVATE ${RIGSTREAM_WASM_COMPILE_FLAGS})
endforeach()
# Each module holds one zfp kernel: the WASM SIMD one (src/simd/simd.h) with -msimd128, the scalar
# one without. Native builds hold both, for the tests.
target_compile_definitions(rigstream_core PRIVATE RIGSTREAM_ZFP_ONE_KERNEL)
# simdjson warns that wasm32 is not 64-bit; its portable fallback kernel is what we want.
target_compile_options(rigstream_simdjson PRIVATE -O3 -Wno-\#pragma-messages)

# The exported C ABI: every function declared in include/rigstream/rigstream.h, as
# cmake/RigstreamAbi.cmake read them from the header (RIGSTREAM_C_ABI_FUNCTIONS). The generated
# JavaScript constants carry the same list (WASM_EXPORTS) for tests/node to check the module.
set(RIGSTREAM_WASM_EXPORT_LIST "")
foreach(name ${RIGSTREAM_C_ABI_FUNCTIONS})
  list(APPEND RIGSTREAM_WASM_EXPORT_LIST "'_${name}'")
endforeach()
list(JOIN RIGSTREAM_WASM_EXPORT_LIST "," RIGSTREAM_WASM_EXPORT_LIST)

# An executable needs a source of its own; the C ABI itself lives in rigstream_core.
set(RIGSTREAM_WASM_STUB "${CMAKE_CURRENT_BINARY_DIR}/rigstream_wasm_module.c")
file(WRITE "${RIGSTREAM_WASM_STUB}" "/* generated: the module's code is in rigstream_core */\n")

add_executable(rigstream_wasm "${RIGSTREAM_WASM_STUB}")
set_target_properties(rigstream_wasm PROPERTIES
  OUTPUT_NAME "rigstream-${RIGSTREAM_WASM_VARIANT}"
  SUFFIX ".mjs")
# Whole archive: the exports are the only references into the core, and the linker must not drop them.
target_link_libraries(rigstream_wasm PRIVATE
  "-Wl,--whole-archive" rigstream_core "-Wl,--no-whole-archive" rigstream_simdjson)
target_link_options(rigstream_wasm PRIVATE
  ${RIGSTREAM_WASM_ISA_FLAGS}
  -O3
  -fno-exceptions
  --no-entry
  "SHELL:-s MODULARIZE=1"
  "SHELL:-s EXPORT_ES6=1"
  "SHELL:-s EXPORT_NAME=createRigstreamModule"
  "SHELL:-s ENVIRONMENT=web,worker"
  "SHELL:-s FILESYSTEM=0"
  "SHELL:-s DYNAMIC_EXECUTION=0"
  "SHELL:-s ALLOW_MEMORY_GROWTH=1"
  "SHELL:-s INITIAL_MEMORY=16777216"
  "SHELL:-s MAXIMUM_MEMORY=${RIGSTREAM_MAX_HEAP_BYTES}"
  "SHELL:-s TOTAL_STACK=1048576"
  "SHELL:-s MALLOC=dlmalloc"
  "SHELL:-s ABORTING_MALLOC=0"
  "SHELL:-s DISABLE_EXCEPTION_CATCHING=1"
  "SHELL:-s SUPPORT_LONGJMP=0"
  "SHELL:-s ASSERTIONS=0"
  # Readable wasm import/export names ("env"."emscripten_resize_heap", "rs_decode"): wasm/index.js
  # supplies its own versions of the runtime imports that touch the heap (see "View lifetime" in
  # docs/npm.md). Emscripten 3.1.6 has no flag for this; linking its (otherwise unused) exports
  # library is the documented condition that turns import/export minification off.
  -lexports.js
  "SHELL:-s EXPORTED_RUNTIME_METHODS=[]"
  "SHELL:-s EXPORTED_FUNCTIONS=[${RIGSTREAM_WASM_EXPORT_LIST}]")
if(RIGSTREAM_WASM_PROFILING)
  target_link_options(rigstream_wasm PRIVATE --profiling-funcs)
endif()

# The JavaScript constants generator (cmake/RigstreamAbi.cmake), compiled from the same sources
# and settings as the module so that what it prints describes this very build. A node program:
# printf goes to process.stdout, and the runtime exits (flushing it) when main returns.
# Emscripten writes it as a CommonJS script, and the repository's package.json declares ES modules:
# a package.json of the build tree's own tells node which this .js is.
rigstream_add_js_constants()
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/package.json"
     "{ \"private\": true, \"type\": \"commonjs\" }\n")
# SINGLE_FILE embeds the .wasm: Emscripten 3.1.6 would otherwise fetch() it by file path, which
# node's own fetch rejects.
target_link_options(rigstream_js_constants PRIVATE
  -O2
  "SHELL:-s ENVIRONMENT=node"
  "SHELL:-s SINGLE_FILE=1"
  "SHELL:-s EXIT_RUNTIME=1")
