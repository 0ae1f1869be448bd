# rigstream — one source tree, two targets: native (CLI, tests, benchmarks, fuzz replays) and
# WebAssembly (Emscripten; see cmake/RigstreamWasm.cmake). The decoder core in src/ is compiled
# unchanged by both.
cmake_minimum_required(VERSION 3.20)
project(rigstream VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(RIGSTREAM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(RIGSTREAM_THIRD_PARTY "${CMAKE_CURRENT_SOURCE_DIR}/third_party" CACHE PATH
    "Where tools/setup.sh put fetched sources (simdjson.cpp)")

if(RIGSTREAM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- the SIMD kernels alone (src/zfp/, src/base64/ over src/simd/, and the error texts), for a
# target where nothing else is at hand: tools/cross-check.sh builds them for AArch64
# (-DRIGSTREAM_KERNELS_ONLY=ON) with the zfp corpus check of native_tests/cross/ and the base64
# tests, and runs both under qemu-user (docs/zfp-decoder.md, "Kernels on other machines"). The
# normal builds compile the same files as part of rigstream_core below.
option(RIGSTREAM_KERNELS_ONLY "Build only the zfp and base64 kernels and their checks (cross builds)" OFF)
if(RIGSTREAM_KERNELS_ONLY)
  file(GLOB RIGSTREAM_KERNEL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/zfp/*.cpp"
       "${CMAKE_CURRENT_SOURCE_DIR}/src/base64/*.cpp")
  add_library(rigstream_kernels STATIC ${RIGSTREAM_KERNEL_SOURCES} "${CMAKE_CURRENT_SOURCE_DIR}/src/error.cpp")
  target_include_directories(rigstream_kernels PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
                                               PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
  target_compile_options(rigstream_kernels PRIVATE -Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion)
  add_executable(rigstream_zfp_corpus_check native_tests/cross/zfp_corpus_check.cpp)
  target_include_directories(rigstream_zfp_corpus_check PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/native_tests")
  target_link_libraries(rigstream_zfp_corpus_check PRIVATE rigstream_kernels)
  # Catch2 is header-only: its folder alone, linked into the build tree, so the cross compiler
  # never sees the host's other headers.
  set(RIGSTREAM_CATCH2_DIR "/usr/include/catch2" CACHE PATH "The host's Catch2 single-header folder")
  file(MAKE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/catch2-include")
  file(CREATE_LINK "${RIGSTREAM_CATCH2_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/catch2-include/catch2" SYMBOLIC)
  add_executable(rigstream_kernel_tests native_tests/main.cpp native_tests/test_base64.cpp)
  target_include_directories(rigstream_kernel_tests SYSTEM PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/catch2-include")
  target_link_libraries(rigstream_kernel_tests PRIVATE rigstream_kernels)
  return()
endif()

# --- simdjson: Debian ships the single header; its simdjson.cpp comes from the source package.
set(SIMDJSON_DIR "${RIGSTREAM_THIRD_PARTY}/simdjson")
if(NOT EXISTS "${SIMDJSON_DIR}/simdjson.cpp")
  message(FATAL_ERROR "simdjson.cpp not found in ${SIMDJSON_DIR}: run tools/setup.sh (npm test does)")
endif()
add_library(rigstream_simdjson STATIC "${SIMDJSON_DIR}/simdjson.cpp")
target_include_directories(rigstream_simdjson SYSTEM PUBLIC "${SIMDJSON_DIR}")
# Always optimised: a debug simdjson would dominate every test and benchmark. Its compiled
# kernels are third-party code and stay uninstrumented in sanitizer builds (the On-Demand code
# we call is inline in simdjson.h and instrumented with ours); that halves the sanitizer build.
target_compile_options(rigstream_simdjson PRIVATE -O2)
if(RIGSTREAM_SANITIZE)
  target_compile_options(rigstream_simdjson PRIVATE -fno-sanitize=all)
endif()
if(EMSCRIPTEN)
  target_compile_definitions(rigstream_simdjson PUBLIC SIMDJSON_EXCEPTIONS=0)
endif()

# --- the decoder core: everything in src/, no dependency but simdjson.
file(GLOB_RECURSE RIGSTREAM_CORE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(rigstream_core STATIC ${RIGSTREAM_CORE_SOURCES})
target_include_directories(rigstream_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
                                          PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(rigstream_core PUBLIC rigstream_simdjson)
target_compile_options(rigstream_core PRIVATE -Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion)
# The zfp block kernel (src/simd/simd.h): SIMD where the target has SSE2, NEON or WASM SIMD, unless
# forced to the scalar one. Native builds hold both kernels either way (rigstream::zfp::Kernel).
option(RIGSTREAM_ZFP_SCALAR "Make the scalar zfp kernel the default one" OFF)
if(RIGSTREAM_ZFP_SCALAR)
  target_compile_definitions(rigstream_core PUBLIC RIGSTREAM_ZFP_SCALAR)
endif()
find_package(glm CONFIG QUIET)
if(glm_FOUND)
  target_link_libraries(rigstream_core PUBLIC glm::glm)
else()
  find_path(GLM_INCLUDE_DIR glm/glm.hpp REQUIRED)
  target_include_directories(rigstream_core SYSTEM PUBLIC "${GLM_INCLUDE_DIR}")
endif()

# The C ABI's export list and heap ceiling, and the generator of the JavaScript constants.
include(cmake/RigstreamAbi.cmake)

if(EMSCRIPTEN)
  include(cmake/RigstreamWasm.cmake OPTIONAL)
  return()
endif()

# --- native generator of the JavaScript constants (the Emscripten build has its own).
rigstream_add_js_constants()

# --- native only: libzfp (encoder for tools, oracle for tests, baseline for benchmarks).
find_package(zfp CONFIG REQUIRED)

file(GLOB_RECURSE RIGSTREAM_TOOL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tools/lib/*.cpp")
add_library(rigstream_tools STATIC ${RIGSTREAM_TOOL_SOURCES})
target_include_directories(rigstream_tools PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/tools/lib")
target_link_libraries(rigstream_tools PUBLIC rigstream_core zfp::zfp)
target_compile_options(rigstream_tools PRIVATE -Wall -Wextra)

file(GLOB RIGSTREAM_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tools/cli/*.cpp")
add_executable(rigstream ${RIGSTREAM_CLI_SOURCES})
target_link_libraries(rigstream PRIVATE rigstream_tools)
target_compile_options(rigstream PRIVATE -Wall -Wextra)
target_compile_definitions(rigstream PRIVATE RIGSTREAM_VERSION="${PROJECT_VERSION}")

enable_testing()
find_package(Catch2 REQUIRED)
include(Catch)
file(GLOB RIGSTREAM_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/native_tests/*.cpp")
add_executable(rigstream_tests ${RIGSTREAM_TEST_SOURCES})
target_link_libraries(rigstream_tests PRIVATE rigstream_tools rigstream_js_module Catch2::Catch2)
target_compile_definitions(rigstream_tests PRIVATE
  RIGSTREAM_SHARED_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../shared/data"
  RIGSTREAM_CLI_PATH="$<TARGET_FILE:rigstream>")
add_dependencies(rigstream_tests rigstream)
set(RIGSTREAM_TEST_LABEL native)
if(RIGSTREAM_SANITIZE)
  set(RIGSTREAM_TEST_LABEL sanitize)
endif()
catch_discover_tests(rigstream_tests PROPERTIES LABELS ${RIGSTREAM_TEST_LABEL})
# The generator program itself: both outputs print and it exits 0.
foreach(mode module dts)
  set(args)
  if(mode STREQUAL dts)
    set(args --dts)
  endif()
  add_test(NAME js_constants.${mode} COMMAND rigstream_js_constants ${args})
  set_tests_properties(js_constants.${mode} PROPERTIES LABELS ${RIGSTREAM_TEST_LABEL}
                       PASS_REGULAR_EXPRESSION "^// Generated by tools/gen/js_constants.cpp")
endforeach()

# The cross-architecture zfp check (native_tests/cross/): the corpus writer (libzfp) and the
# checker, run here on this machine's kernels; the checker must also refuse a corpus whose
# values were altered by one bit. tools/cross-check.sh runs the AArch64 build of the checker.
add_executable(rigstream_zfp_corpus_write native_tests/cross/zfp_corpus_write.cpp)
add_executable(rigstream_zfp_corpus_check native_tests/cross/zfp_corpus_check.cpp)
foreach(program rigstream_zfp_corpus_write rigstream_zfp_corpus_check)
  target_include_directories(${program} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/native_tests")
  target_link_libraries(${program} PRIVATE rigstream_tools)
endforeach()
set(RIGSTREAM_ZFP_CORPUS "${CMAKE_CURRENT_BINARY_DIR}/zfp-corpus.bin")
add_test(NAME zfp_corpus.write COMMAND rigstream_zfp_corpus_write "${RIGSTREAM_ZFP_CORPUS}" --float 600 --double 400)
add_test(NAME zfp_corpus.check COMMAND rigstream_zfp_corpus_check "${RIGSTREAM_ZFP_CORPUS}")
add_test(NAME zfp_corpus.tampered COMMAND rigstream_zfp_corpus_write "${RIGSTREAM_ZFP_CORPUS}.tampered" --float 20 --double 0 --flip-last-value)
add_test(NAME zfp_corpus.refuses_tampered COMMAND rigstream_zfp_corpus_check "${RIGSTREAM_ZFP_CORPUS}.tampered")
set_tests_properties(zfp_corpus.write PROPERTIES LABELS ${RIGSTREAM_TEST_LABEL} FIXTURES_SETUP zfp_corpus)
set_tests_properties(zfp_corpus.check PROPERTIES LABELS ${RIGSTREAM_TEST_LABEL} FIXTURES_REQUIRED zfp_corpus
                     PASS_REGULAR_EXPRESSION "^ok: 1000 cases, kernels scalar, [a-z0-9]+ ")
set_tests_properties(zfp_corpus.tampered PROPERTIES LABELS ${RIGSTREAM_TEST_LABEL} FIXTURES_SETUP zfp_tampered)
set_tests_properties(zfp_corpus.refuses_tampered PROPERTIES LABELS ${RIGSTREAM_TEST_LABEL} FIXTURES_REQUIRED zfp_tampered
                     PASS_REGULAR_EXPRESSION "^FAIL: scalar kernel, case 19 [(]float32[)]: value [0-9]+ differs")

file(GLOB RIGSTREAM_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp")
list(FILTER RIGSTREAM_BENCH_SOURCES EXCLUDE REGEX "/bench_(metrics|fields)\\.cpp$")  # own programs
if(RIGSTREAM_BENCH_SOURCES)
  add_executable(rigstream_bench ${RIGSTREAM_BENCH_SOURCES})
  target_link_libraries(rigstream_bench PRIVATE rigstream_tools)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_fields.cpp")
  add_executable(rigstream_bench_fields bench/bench_fields.cpp)
  target_link_libraries(rigstream_bench_fields PRIVATE rigstream_core)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_metrics.cpp")
  add_executable(rigstream_bench_metrics bench/bench_metrics.cpp)
  target_link_libraries(rigstream_bench_metrics PRIVATE rigstream_tools)
endif()

# Fuzz targets (fuzz/*.cpp, each defining LLVMFuzzerTestOneInput) build in every build with a
# replay main, so ctest replays the checked-in corpus and the targets never rot.
include(cmake/RigstreamFuzz.cmake OPTIONAL)
