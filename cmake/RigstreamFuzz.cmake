# cmake/RigstreamFuzz.cmake — the fuzz targets of fuzz/ (docs/fuzzing.md), included by
# CMakeLists.txt in native builds after rigstream_core and rigstream_tools exist.
#
# Every fuzz/fuzz_<name>.cpp defines LLVMFuzzerTestOneInput and becomes executable fuzz_<name>:
#   default build          linked with fuzz/replay_main.cpp (any compiler); ctest test
#                          fuzz_replay.<name> runs it on the checked-in corpus fuzz/corpus/<name>/
#   -DRIGSTREAM_FUZZ=ON    (clang only) a real libFuzzer binary with ASan and UBSan, and the
#                          libraries it links instrumented for coverage; the ctest test then runs
#                          the corpus once with -runs=0. tools/fuzz.sh drives the campaigns.
# Tests carry the label `fuzz`. The custom target `rigstream_fuzzers` builds just the targets.

option(RIGSTREAM_FUZZ "Build the fuzz targets as libFuzzer binaries (clang, ASan + UBSan)" OFF)

set(RIGSTREAM_FUZZ_DIR "${CMAKE_CURRENT_SOURCE_DIR}/fuzz")
file(GLOB RIGSTREAM_FUZZ_TARGET_SOURCES CONFIGURE_DEPENDS "${RIGSTREAM_FUZZ_DIR}/fuzz_*.cpp")

set(RIGSTREAM_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                         -fno-omit-frame-pointer -g)
if(RIGSTREAM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RIGSTREAM_FUZZ=ON needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  # Coverage feedback and sanitizer checks inside the code under test, not only in the targets.
  foreach(lib rigstream_core rigstream_tools rigstream_simdjson)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                          -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  endforeach()
endif()

add_custom_target(rigstream_fuzzers)
foreach(source ${RIGSTREAM_FUZZ_TARGET_SOURCES})
  get_filename_component(target "${source}" NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" corpus_name "${target}")
  if(RIGSTREAM_FUZZ)
    add_executable(${target} "${source}")
    target_compile_options(${target} PRIVATE ${RIGSTREAM_FUZZ_FLAGS})
    target_link_options(${target} PRIVATE ${RIGSTREAM_FUZZ_FLAGS})
    set(replay_args -runs=0)
  else()
    add_executable(${target} "${source}" "${RIGSTREAM_FUZZ_DIR}/replay_main.cpp")
    set(replay_args)
  endif()
  target_include_directories(${target} PRIVATE "${RIGSTREAM_FUZZ_DIR}")
  target_link_libraries(${target} PRIVATE rigstream_tools)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  add_dependencies(rigstream_fuzzers ${target})
  add_test(NAME fuzz_replay.${corpus_name}
           COMMAND ${target} ${replay_args} "${RIGSTREAM_FUZZ_DIR}/corpus/${corpus_name}")
  set_tests_properties(fuzz_replay.${corpus_name} PROPERTIES LABELS fuzz)
endforeach()

# Writes the project-made seed corpora (small segments, zfp streams, base64 texts, BVH clips)
# into a directory: `fuzz_seeds DIR` creates DIR/<name>/ for every target.
add_executable(fuzz_seeds "${RIGSTREAM_FUZZ_DIR}/make_seeds.cpp")
target_include_directories(fuzz_seeds PRIVATE "${RIGSTREAM_FUZZ_DIR}")
target_link_libraries(fuzz_seeds PRIVATE rigstream_tools)
if(RIGSTREAM_FUZZ)  # it links the instrumented libraries, so it needs their runtimes
  target_link_options(fuzz_seeds PRIVATE -fsanitize=address,undefined)
endif()
add_dependencies(rigstream_fuzzers fuzz_seeds)
