// decode_segment against the JSONTestSuite corpus (nst/JSONTestSuite, test_parsing/): malformed
// JSON is always rejected as json_syntax, well-formed JSON never is, and nothing crashes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <dirent.h>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "rigstream/segment.h"

using rigstream::ErrorCode;

namespace {

const std::string kSuiteDir = std::string(RIGSTREAM_SHARED_DATA) + "/json-test-suite";

// The corpus files whose names start with `prefix` ("n_", "y_", "i_"), sorted.
std::vector<std::string> suite_files(const std::string& prefix) {
  std::vector<std::string> names;
  if (DIR* dir = opendir(kSuiteDir.c_str())) {
    while (const dirent* entry = readdir(dir)) {
      const std::string name = entry->d_name;
      if (name.compare(0, prefix.size(), prefix) == 0 && name.size() > 5 &&
          name.compare(name.size() - 5, 5, ".json") == 0)
        names.push_back(name);
    }
    closedir(dir);
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string read_file(const std::string& name) {
  std::ifstream in(kSuiteDir + "/" + name, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

rigstream::Error decode_text(const std::string& text) {
  auto result = rigstream::decode_segment(reinterpret_cast<const uint8_t*>(text.data()),
                                          text.size());
  return result.error();
}

// Deepest nesting of brackets outside strings: a crude scan, only right for the corpus' files.
size_t bracket_depth(const std::string& text) {
  size_t depth = 0, deepest = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

// "n_a.json n_b.json ...": the files a test read, for its report.
std::string listing(const std::vector<std::string>& files) {
  std::string text;
  for (const auto& name : files) text += (text.empty() ? "" : " ") + name;
  return text;
}

}  // namespace

TEST_CASE("every n_ file of JSONTestSuite is rejected as json_syntax", "[json][segment]") {
  const auto files = suite_files("n_");
  REQUIRE(files.size() > 100);
  const uint32_t max_depth = rigstream::DecodeOptions{}.limits.max_json_depth;
  size_t depth_limited = 0;
  for (const auto& name : files) {
    const std::string text = read_file(name);
    const rigstream::Error error = decode_text(text);
    INFO(name << " -> " << rigstream::error_code_name(error.code) << " " << error.to_string());
    // The walk meets the nesting limit before the defect of a document nested deeper than it.
    if (bracket_depth(text) > max_depth) {
      CHECK(error.code == ErrorCode::limit_exceeded);
      ++depth_limited;
    } else {
      CHECK(error.code == ErrorCode::json_syntax);
    }
  }
  WARN("read " << files.size() << " n_ files from " << kSuiteDir << " (" << depth_limited
               << " deeper than the nesting limit): " << listing(files));
}

TEST_CASE("no y_ file of JSONTestSuite is rejected as json_syntax", "[json][segment]") {
  const auto files = suite_files("y_");
  REQUIRE(files.size() > 50);
  for (const auto& name : files) {
    const rigstream::Error error = decode_text(read_file(name));
    INFO(name << " -> " << rigstream::error_code_name(error.code) << " " << error.to_string());
    // Valid JSON but never a segment: the root is not an object, or the object lacks keys.
    CHECK(error.code != ErrorCode::ok);
    CHECK(error.code != ErrorCode::json_syntax);
    CHECK((error.code == ErrorCode::wrong_type || error.code == ErrorCode::missing_key));
  }
  WARN("read " << files.size() << " y_ files: " << listing(files));
}

TEST_CASE("i_ files of JSONTestSuite are accepted or rejected without crashing", "[json][segment]") {
  const auto files = suite_files("i_");
  REQUIRE(files.size() > 10);
  for (const auto& name : files) {
    const rigstream::Error error = decode_text(read_file(name));
    INFO(name << " -> " << rigstream::error_code_name(error.code) << " " << error.to_string());
    CHECK(error.code != ErrorCode::ok);
    CHECK(!error.message.empty());
  }
  WARN("read " << files.size() << " i_ files: " << listing(files));
}

TEST_CASE("every n_ file embedded as an unknown key of a valid segment makes it json_syntax",
          "[json][segment]") {
  // A valid segment but for its last rig's unknown key, so every known key passes first.
  const std::string head =
      "{\"version\": \"0.3.0\", \"header\": {\"startFrame\": 0, \"endFrame\": 0, \"fps\": 1}, "
      "\"rigs\": [{\"id\": \"r\", \"loc\": \"\", \"extra\": ";
  const auto files = suite_files("n_");
  REQUIRE(files.size() > 100);
  const uint32_t max_depth = rigstream::DecodeOptions{}.limits.max_json_depth;
  for (const auto& name : files) {
    const std::string text = read_file(name);
    const rigstream::Error error = decode_text(head + text + "}]}");
    INFO(name << " -> " << rigstream::error_code_name(error.code) << " " << error.to_string());
    if (bracket_depth(text) + 3 > max_depth) {  // root, "rigs" and the rig enclose it
      CHECK(error.code == ErrorCode::limit_exceeded);
    } else {
      CHECK(error.code == ErrorCode::json_syntax);
    }
  }
}
