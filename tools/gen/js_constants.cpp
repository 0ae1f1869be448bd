// rigstream_js_constants [--dts]: prints the JavaScript constants module (tools/gen/js_module.h)
// to stdout, or with --dts its TypeScript declarations. Built natively and, with Emscripten, as a
// program node runs, so the npm package's constants come from the sources its module was built
// from (tools/build-wasm.sh writes them to dist/constants.js and dist/constants.d.ts).
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>

#include "js_module.h"

int main(int argc, char** argv) {
  const bool dts = argc == 2 && std::strcmp(argv[1], "--dts") == 0;
  if (argc > 2 || (argc == 2 && !dts)) {
    std::fputs("usage: rigstream_js_constants [--dts]\n", stderr);
    return 2;
  }
  std::ostringstream text;
  if (dts)
    rigstream::gen::write_js_declarations(text);
  else
    rigstream::gen::write_js_module(text);
  // printf-family output: what an Emscripten program under node writes to process.stdout.
  const std::string out = text.str();
  return std::fwrite(out.data(), 1, out.size(), stdout) == out.size() && std::fflush(stdout) == 0
             ? 0
             : 1;
}
