// Strict JSON walking over simdjson On-Demand (see json_walk.h).
#include "segment/json_walk.h"

#include <cstdio>
#include <cstring>

namespace rigstream {
namespace json {
namespace {

bool is_json_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// `token` is `literal` followed only by whitespace.
bool is_literal(std::string_view token, std::string_view literal) {
  if (token.substr(0, literal.size()) != literal) return false;
  for (size_t i = literal.size(); i < token.size(); ++i)
    if (!is_json_space(token[i])) return false;
  return true;
}

Error wrong_type(const Path& path, const char* expected, od::json_type found) {
  return make_error(ErrorCode::wrong_type, path.str(),
                    std::string("must be ") + expected + ", found " + type_name(found));
}

Error expect_type(od::value& value, const Path& path, od::json_type expected, const char* what) {
  od::json_type type;
  if (auto code = value.type().get(type)) return syntax_error(path, code);
  if (type != expected) return wrong_type(path, what, type);
  return {};
}

Error validate_object(od::object object, const Path& path, uint32_t depth, uint32_t max_depth) {
  for (auto field_result : object) {
    od::field field;
    if (auto code = std::move(field_result).get(field)) return syntax_error(path, code);
    std::string_view key;
    if (auto code = field.unescaped_key().get(key)) return syntax_error(path, code);
    const Path child = path.child(key);
    if (Error e = validate_value(field.value(), child, depth + 1, max_depth); e.code != ErrorCode::ok)
      return e;
  }
  return {};
}

Error validate_array(od::array array, const Path& path, uint32_t depth, uint32_t max_depth) {
  int64_t index = 0;
  for (auto element_result : array) {
    od::value element;
    if (auto code = std::move(element_result).get(element)) return syntax_error(path.item(index), code);
    if (Error e = validate_value(element, path.item(index), depth + 1, max_depth);
        e.code != ErrorCode::ok)
      return e;
    ++index;
  }
  return {};
}

// Scalars are checked from their raw token: On-Demand skips an unconsumed scalar correctly, and
// the token check accepts every grammatical number, even those no C++ type holds.
Error validate_scalar_token(std::string_view token, od::json_type type, const Path& path) {
  bool ok = false;
  switch (type) {
    case od::json_type::number: ok = is_json_number(token); break;
    case od::json_type::boolean: ok = is_literal(token, "true") || is_literal(token, "false"); break;
    case od::json_type::null: ok = is_literal(token, "null"); break;
    default: break;
  }
  return ok ? Error{} : syntax_error(path, "a malformed number or literal");
}

}  // namespace

uint32_t effective_max_depth(uint32_t max_depth) noexcept {
  return max_depth < kSegmentDepth ? kSegmentDepth : max_depth;
}

std::string Path::str() const {
  if (parent == nullptr) return std::string();
  std::string text = parent->str();
  if (index >= 0) {
    text += '[';
    text += std::to_string(index);
    text += ']';
  } else {
    if (!text.empty()) text += '.';
    text.append(key.data(), key.size());
  }
  return text;
}

Error syntax_error(const Path& path, simdjson::error_code code) {
  return syntax_error(path, simdjson::error_message(code));
}

Error syntax_error(const Path& path, const char* what) {
  std::string message = "the input is not well-formed JSON (";
  message += what;
  message += ')';
  return make_error(ErrorCode::json_syntax, path.str(), std::move(message));
}

const char* type_name(od::json_type type) noexcept {
  switch (type) {
    case od::json_type::array: return "an array";
    case od::json_type::object: return "an object";
    case od::json_type::number: return "a number";
    case od::json_type::string: return "a string";
    case od::json_type::boolean: return "a boolean";
    case od::json_type::null: return "null";
  }
  return "an unknown value";
}

bool is_json_number(std::string_view token) noexcept {
  size_t i = 0;
  const size_t n = token.size();
  if (i < n && token[i] == '-') ++i;
  if (i >= n || !is_digit(token[i])) return false;
  if (token[i] == '0') {
    ++i;
  } else {
    while (i < n && is_digit(token[i])) ++i;
  }
  if (i < n && token[i] == '.') {
    ++i;
    if (i >= n || !is_digit(token[i])) return false;
    while (i < n && is_digit(token[i])) ++i;
  }
  if (i < n && (token[i] == 'e' || token[i] == 'E')) {
    ++i;
    if (i < n && (token[i] == '+' || token[i] == '-')) ++i;
    if (i >= n || !is_digit(token[i])) return false;
    while (i < n && is_digit(token[i])) ++i;
  }
  for (; i < n; ++i)
    if (!is_json_space(token[i])) return false;
  return true;
}

Error validate_value(od::value& value, const Path& path, uint32_t depth, uint32_t max_depth) {
  od::json_type type;
  if (auto code = value.type().get(type)) return syntax_error(path, code);
  const bool container = type == od::json_type::object || type == od::json_type::array;
  if (container && depth > effective_max_depth(max_depth)) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "JSON nesting is deeper than the limit of %u levels",
                  effective_max_depth(max_depth));
    return make_error(ErrorCode::limit_exceeded, path.str(), buffer);
  }
  switch (type) {
    case od::json_type::object: {
      od::object object;
      if (auto code = value.get_object().get(object)) return syntax_error(path, code);
      return validate_object(object, path, depth, max_depth);
    }
    case od::json_type::array: {
      od::array array;
      if (auto code = value.get_array().get(array)) return syntax_error(path, code);
      return validate_array(array, path, depth, max_depth);
    }
    case od::json_type::string: {
      std::string_view text;
      if (auto code = value.get_string().get(text)) return syntax_error(path, code);
      return {};
    }
    default:
      return validate_scalar_token(value.raw_json_token(), type, path);
  }
}

bool at_document_end(od::document& doc) {
  // current_location() reports OUT_OF_BOUNDS exactly when no token is left.
  return doc.current_location().error() == simdjson::OUT_OF_BOUNDS;
}

Error validate_document(od::document& doc, std::string_view input, uint32_t max_depth) {
  const Path root = root_path();
  od::json_type type;
  if (auto code = doc.type().get(type)) return syntax_error(root, code);
  if (type == od::json_type::object || type == od::json_type::array) {
    od::value value;
    if (auto code = doc.get_value().get(value)) return syntax_error(root, code);
    if (Error e = validate_value(value, root, 1, max_depth); e.code != ErrorCode::ok) return e;
    if (!at_document_end(doc)) return syntax_error(root, "content follows the root value");
    return {};
  }
  // A scalar root: its raw token runs to the next token, so only whitespace may follow it.
  std::string_view token;
  if (auto code = doc.raw_json_token().get(token)) return syntax_error(root, code);
  const size_t token_end = static_cast<size_t>(token.data() - input.data()) + token.size();
  for (size_t i = token_end; i < input.size(); ++i)
    if (!is_json_space(input[i])) return syntax_error(root, "content follows the root value");
  if (type == od::json_type::string) {
    std::string_view text;
    if (auto code = doc.get_string().get(text)) return syntax_error(root, code);
    return {};
  }
  return validate_scalar_token(token, type, root);
}

Error get_string(od::value& value, const Path& path, std::string_view& out) {
  if (Error e = expect_type(value, path, od::json_type::string, "a string"); e.code != ErrorCode::ok)
    return e;
  if (auto code = value.get_string().get(out)) return syntax_error(path, code);
  return {};
}

// The characters of a string token ("..." and the whitespace after it, as raw_json_token gives
// it) when they hold no escape, so that they are the string's value as written; false otherwise.
bool unescaped_contents(std::string_view token, std::string_view& out) {
  size_t end = token.size();
  while (end > 0 && is_json_space(token[end - 1])) --end;
  if (end < 2 || token[0] != '"' || token[end - 1] != '"') return false;
  // The token runs from the opening quote to the next structural character, so the closing
  // quote is its last quote and any quote before it is escaped: no backslash, no escape at all.
  const std::string_view inner = token.substr(1, end - 2);
  if (std::memchr(inner.data(), '\\', inner.size())) return false;
  out = inner;
  return true;
}

Error get_string_in_place(od::value& value, const Path& path, const PayloadCut& cut,
                          std::string_view& out) {
  if (Error e = expect_type(value, path, od::json_type::string, "a string"); e.code != ErrorCode::ok)
    return e;
  std::string_view inner;
  if (!unescaped_contents(value.raw_json_token(), inner)) return get_string(value, path, out);
  od::raw_json_string raw;  // consumes the value without unescaping it
  if (auto code = value.get_raw_json_string().get(raw)) return syntax_error(path, code);
  if (!inner.empty() || !cut.original_contents(inner.data(), out)) out = inner;
  return {};
}

Error get_int64(od::value& value, const Path& path, int64_t& out) {
  if (Error e = expect_type(value, path, od::json_type::number, "an integer");
      e.code != ErrorCode::ok)
    return e;
  const std::string_view token = value.raw_json_token();
  if (!is_json_number(token)) return syntax_error(path, "a malformed number");
  if (token.find_first_of(".eE") != std::string_view::npos)
    return make_error(ErrorCode::wrong_type, path.str(),
                      "must be an integer written without fraction or exponent");
  if (value.get_int64().get(out))
    return make_error(ErrorCode::bad_value, path.str(), "is outside the 64-bit integer range");
  return {};
}

Error get_double(od::value& value, const Path& path, double& out) {
  if (Error e = expect_type(value, path, od::json_type::number, "a number"); e.code != ErrorCode::ok)
    return e;
  const std::string_view token = value.raw_json_token();
  if (!is_json_number(token)) return syntax_error(path, "a malformed number");
  if (value.get_double().get(out))
    return make_error(ErrorCode::bad_value, path.str(), "is outside the range of a double");
  return {};
}

Error get_object(od::value& value, const Path& path, od::object& out) {
  if (Error e = expect_type(value, path, od::json_type::object, "an object");
      e.code != ErrorCode::ok)
    return e;
  if (auto code = value.get_object().get(out)) return syntax_error(path, code);
  return {};
}

Error get_array(od::value& value, const Path& path, od::array& out) {
  if (Error e = expect_type(value, path, od::json_type::array, "an array"); e.code != ErrorCode::ok)
    return e;
  if (auto code = value.get_array().get(out)) return syntax_error(path, code);
  return {};
}

}  // namespace json
}  // namespace rigstream
