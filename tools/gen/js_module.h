// tools/gen/js_module.h — the JavaScript view of the C++ constants that cross the WASM boundary.
//
// Writes an ES module (and its TypeScript declarations) whose every value is read from the C++
// owners: the lists of rigstream/codes.h, rigstream::Limits{}, the skeleton tables of
// rigstream/pose.h and two facts of the build that CMake passes in (the exported C ABI functions,
// the WASM heap ceiling). The JavaScript side imports this module instead of retyping them.
// tools/gen/js_constants.cpp is the command-line wrapper; tests call these directly.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace rigstream {
namespace gen {

// One exported constant: its JavaScript name, a sentence for people, its value as JavaScript text
// and its TypeScript type. The module and the declarations are both printed from this one table.
struct JsConstant {
  std::string name, doc, value, type;
};

std::vector<JsConstant> js_constants();

// The ES module: `export const NAME = Object.freeze(...)` for each constant.
void write_js_module(std::ostream& out);

// The matching .d.ts: `export const NAME: TYPE;` plus the string-literal union types.
void write_js_declarations(std::ostream& out);

}  // namespace gen
}  // namespace rigstream
