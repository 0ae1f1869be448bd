# cmake/RigstreamAbi.cmake — what both builds (native and Emscripten) know about the C ABI, each
# fact stated once. Included by CMakeLists.txt after rigstream_core exists.
#
#   RIGSTREAM_C_ABI_FUNCTIONS  every function declared in include/rigstream/rigstream.h, read from
#                              the header: the WASM module exports exactly these
#   RIGSTREAM_MAX_HEAP_BYTES   the most memory the WASM module may grow to (-sMAXIMUM_MEMORY)
#   rigstream_add_js_constants()  the generator of tools/gen/ that prints these, the codes of
#                              include/rigstream/codes.h and the skeleton tables as a JS module

set(RIGSTREAM_MAX_HEAP_BYTES 2147483648)  # 2 GiB: wasm32 pointers and JS typed arrays stay safe

set(RIGSTREAM_ABI_HEADER "${CMAKE_CURRENT_LIST_DIR}/../include/rigstream/rigstream.h")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${RIGSTREAM_ABI_HEADER}")
file(READ "${RIGSTREAM_ABI_HEADER}" _rigstream_abi_text)
# A declaration starts in column 0 with its return type and names its function before the first
# "(" of the line; comment lines start with "/*" or " *", preprocessor lines with "#".
string(REGEX MATCHALL "\n[A-Za-z_][^\n(]*[ *]rs_[a-z0-9_]+\\(" _rigstream_abi_decls
       "${_rigstream_abi_text}")
set(RIGSTREAM_C_ABI_FUNCTIONS)
foreach(_decl IN LISTS _rigstream_abi_decls)
  string(REGEX MATCH "rs_[a-z0-9_]+\\($" _name "${_decl}")
  string(REGEX REPLACE "\\($" "" _name "${_name}")
  list(APPEND RIGSTREAM_C_ABI_FUNCTIONS "${_name}")
endforeach()
list(REMOVE_DUPLICATES RIGSTREAM_C_ABI_FUNCTIONS)
if(NOT "rs_decode" IN_LIST RIGSTREAM_C_ABI_FUNCTIONS OR
   NOT "rs_rig_pose" IN_LIST RIGSTREAM_C_ABI_FUNCTIONS)
  message(FATAL_ERROR "C ABI declarations not found in ${RIGSTREAM_ABI_HEADER}: "
                      "${RIGSTREAM_C_ABI_FUNCTIONS}")
endif()

# rigstream_js_module: the generator as a library (native_tests call it); rigstream_js_constants:
# the program printing it (`rigstream_js_constants [--dts]`). Emscripten builds it as a program
# node runs.
function(rigstream_add_js_constants)
  set(gen "${PROJECT_SOURCE_DIR}/tools/gen")
  add_library(rigstream_js_module STATIC "${gen}/js_module.cpp")
  target_include_directories(rigstream_js_module PUBLIC "${gen}")
  target_link_libraries(rigstream_js_module PUBLIC rigstream_core)
  list(JOIN RIGSTREAM_C_ABI_FUNCTIONS "," exports)
  target_compile_definitions(rigstream_js_module PRIVATE
    "RIGSTREAM_WASM_EXPORTS=\"${exports}\""
    "RIGSTREAM_MAX_HEAP_BYTES=${RIGSTREAM_MAX_HEAP_BYTES}ull")
  target_compile_options(rigstream_js_module PRIVATE -Wall -Wextra)
  add_executable(rigstream_js_constants "${gen}/js_constants.cpp")
  target_link_libraries(rigstream_js_constants PRIVATE rigstream_js_module)
  target_compile_options(rigstream_js_constants PRIVATE -Wall -Wextra)
endfunction()
