// BVH parsing and the BVH's own forward kinematics (tools/lib/bvh.h).
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cctype>
#include <cstring>
#include <strings.h>
#include <fstream>
#include <sstream>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bvh.h"

namespace rigstream {
namespace tools {
namespace bvh {
namespace {

Error fail(ErrorCode code, int line, std::string message) {
  return Error{code, line, std::move(message)};
}

// The text as lines of whitespace-separated tokens; '\r' counts as whitespace so LF, CRLF and
// mixed endings read alike.
struct Lines {
  const std::string& text;
  size_t pos = 0;
  int number = 0;

  bool next(std::vector<std::string>& tokens, std::string& raw) {
    tokens.clear();
    if (pos >= text.size()) return false;
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    raw.assign(text, pos, end - pos);
    pos = end + 1;
    ++number;
    size_t i = 0;
    while (i < raw.size()) {
      while (i < raw.size() && std::isspace(static_cast<unsigned char>(raw[i]))) ++i;
      size_t j = i;
      while (j < raw.size() && !std::isspace(static_cast<unsigned char>(raw[j]))) ++j;
      if (j > i) tokens.emplace_back(raw, i, j - i);
      i = j;
    }
    return true;
  }
  // Next line that has tokens.
  bool next_nonempty(std::vector<std::string>& tokens, std::string& raw) {
    while (next(tokens, raw))
      if (!tokens.empty()) return true;
    return false;
  }
};

bool parse_double(const std::string& token, double& out) {
  if (token.empty()) return false;
  const char* begin = token.c_str();
  char* end = nullptr;
  errno = 0;
  out = std::strtod(begin, &end);
  return end == begin + token.size() && std::isfinite(out);
}

bool parse_channel(const std::string& token, Channel& out) {
  static const struct { const char* name; Channel channel; } kNames[] = {
      {"xposition", Channel::x_position}, {"yposition", Channel::y_position},
      {"zposition", Channel::z_position}, {"xrotation", Channel::x_rotation},
      {"yrotation", Channel::y_rotation}, {"zrotation", Channel::z_rotation}};
  std::string lower(token);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const auto& n : kNames)
    if (lower == n.name) { out = n.channel; return true; }
  return false;
}

bool keyword(const std::vector<std::string>& t, const char* word) {
  return !t.empty() && strcasecmp(t[0].c_str(), word) == 0;
}

// Name after ROOT / JOINT: the rest of the line, trimmed (names may contain spaces).
std::string rest_of_line(const std::string& raw, const std::string& first_token) {
  size_t at = raw.find(first_token) + first_token.size();
  size_t end = raw.size();
  while (at < end && std::isspace(static_cast<unsigned char>(raw[at]))) ++at;
  while (end > at && std::isspace(static_cast<unsigned char>(raw[end - 1]))) --end;
  return raw.substr(at, end - at);
}

class Parser {
 public:
  Parser(const std::string& text, Clip& clip, const ParseLimits& limits)
      : lines_{text}, clip_(clip), limits_(limits) {}

  Error run() {
    if (!lines_.next_nonempty(tokens_, raw_) || !keyword(tokens_, "HIERARCHY"))
      return fail(ErrorCode::syntax, lines_.number, "expected HIERARCHY at the start");
    if (!lines_.next_nonempty(tokens_, raw_) || !keyword(tokens_, "ROOT"))
      return fail(ErrorCode::syntax, lines_.number, "expected ROOT after HIERARCHY");
    Error e = parse_hierarchy();
    if (!e.ok()) return e;
    if (!lines_.next_nonempty(tokens_, raw_))
      return fail(ErrorCode::syntax, lines_.number, "expected MOTION after the hierarchy");
    if (keyword(tokens_, "ROOT"))
      return fail(ErrorCode::syntax, lines_.number, "more than one ROOT is not supported");
    if (!keyword(tokens_, "MOTION"))
      return fail(ErrorCode::syntax, lines_.number, "expected MOTION, got '" + tokens_[0] + "'");
    return parse_motion();
  }

 private:
  // One joint block being read.
  struct Open {
    int node;
    bool have_offset = false, have_channels = false;
    int children = 0;
  };

  // At the ROOT line: reads the whole hierarchy up to the root's closing brace. Iterative, with
  // an explicit stack, so deep nesting cannot overflow the call stack.
  Error parse_hierarchy() {
    std::vector<Open> stack;
    Error e = open_joint(-1, false, stack);
    if (!e.ok()) return e;
    while (!stack.empty()) {
      if (!lines_.next_nonempty(tokens_, raw_))
        return fail(ErrorCode::syntax, lines_.number, "missing '}' for the joint opened at line " +
                    std::to_string(clip_.nodes[stack.back().node].line));
      Open& top = stack.back();
      Node& node = clip_.nodes[top.node];
      if (tokens_[0] == "}") {
        if (tokens_.size() > 1) return fail(ErrorCode::syntax, lines_.number, "unexpected text after '}'");
        if (!top.have_offset) return fail(ErrorCode::syntax, node.line, "joint " + node.name + " has no OFFSET");
        if (!node.end_site && top.children == 0)
          return fail(ErrorCode::syntax, node.line, "joint " + node.name + " has neither children nor an End Site");
        stack.pop_back();
      } else if (keyword(tokens_, "OFFSET")) {
        if (top.have_offset) return fail(ErrorCode::syntax, lines_.number, "second OFFSET in one joint");
        if (tokens_.size() != 4) return fail(ErrorCode::syntax, lines_.number, "OFFSET expects 3 numbers");
        for (int k = 0; k < 3; ++k)
          if (!parse_double(tokens_[1 + k], node.offset[k]))
            return fail(ErrorCode::bad_number, lines_.number, "bad number '" + tokens_[1 + k] + "' in OFFSET");
        top.have_offset = true;
      } else if (keyword(tokens_, "CHANNELS")) {
        if (node.end_site) return fail(ErrorCode::syntax, lines_.number, "End Site cannot have CHANNELS");
        if (top.have_channels) return fail(ErrorCode::syntax, lines_.number, "second CHANNELS in one joint");
        e = parse_channels(node);
        if (!e.ok()) return e;
        top.have_channels = true;
      } else if (keyword(tokens_, "JOINT") || keyword(tokens_, "End")) {
        const bool end_site = keyword(tokens_, "End");
        if (node.end_site) return fail(ErrorCode::syntax, lines_.number, "End Site cannot have children");
        if (end_site && (tokens_.size() != 2 || strcasecmp(tokens_[1].c_str(), "Site") != 0))
          return fail(ErrorCode::syntax, lines_.number, "expected 'End Site'");
        ++top.children;
        e = open_joint(top.node, end_site, stack);  // may reallocate: `top` is not used after
        if (!e.ok()) return e;
      } else {
        return fail(ErrorCode::syntax, lines_.number, "unexpected '" + tokens_[0] + "' in joint " + node.name);
      }
    }
    return Error{};
  }

  // At a ROOT / JOINT / End Site line: adds the node and reads its '{'.
  Error open_joint(int parent, bool end_site, std::vector<Open>& stack) {
    const int line = lines_.number;
    if (clip_.nodes.size() >= limits_.max_nodes)
      return fail(ErrorCode::limit_exceeded, line, "more than " + std::to_string(limits_.max_nodes) + " joints");
    Node node;
    node.parent = parent;
    node.end_site = end_site;
    node.line = line;
    if (end_site) {
      node.name = clip_.nodes[parent].name + "/End";
    } else {
      node.name = rest_of_line(raw_, tokens_[0]);
      if (node.name.empty()) return fail(ErrorCode::syntax, line, tokens_[0] + " without a name");
    }
    const int index = static_cast<int>(clip_.nodes.size());
    clip_.nodes.push_back(node);
    if (!lines_.next_nonempty(tokens_, raw_) || tokens_[0] != "{")
      return fail(ErrorCode::syntax, lines_.number, "expected '{' after " + clip_.nodes[index].name);
    if (tokens_.size() > 1) return fail(ErrorCode::syntax, lines_.number, "unexpected text after '{'");
    Open open;
    open.node = index;
    stack.push_back(open);
    return Error{};
  }

  Error parse_channels(Node& node) {
    const int line = lines_.number;
    double count = 0;
    if (tokens_.size() < 2 || !parse_double(tokens_[1], count) || count != std::floor(count))
      return fail(ErrorCode::bad_channel, line, "CHANNELS expects a count");
    if (count < 1 || count > 6)
      return fail(ErrorCode::bad_channel, line, "CHANNELS expects 1..6 channels, got " + tokens_[1]);
    if (tokens_.size() != 2 + static_cast<size_t>(count))
      return fail(ErrorCode::bad_channel, line, "CHANNELS " + tokens_[1] + " lists " + std::to_string(tokens_.size() - 2) + " names");
    unsigned seen = 0;
    for (size_t k = 2; k < tokens_.size(); ++k) {
      Channel c;
      if (!parse_channel(tokens_[k], c)) return fail(ErrorCode::bad_channel, line, "unknown channel '" + tokens_[k] + "'");
      const unsigned bit = 1u << static_cast<unsigned>(c);
      if (seen & bit) return fail(ErrorCode::bad_channel, line, "channel '" + tokens_[k] + "' listed twice");
      seen |= bit;
      node.channels.push_back(c);
    }
    node.first_channel = clip_.channel_count;
    clip_.channel_count += static_cast<uint32_t>(node.channels.size());
    return Error{};
  }

  Error parse_motion() {
    // "Frames: N" and "Frame Time: T" (tokens may or may not be split at the colon)
    if (!lines_.next_nonempty(tokens_, raw_)) return fail(ErrorCode::syntax, lines_.number, "expected Frames:");
    std::string joined;
    for (const auto& t : tokens_) joined += t + " ";
    double frames = 0, frame_time = 0;
    if (!parse_labelled(joined, "frames", frames) || frames < 0 || frames != std::floor(frames))
      return fail(ErrorCode::syntax, lines_.number, "expected 'Frames: <count>'");
    if (frames > static_cast<double>(limits_.max_frames))
      return fail(ErrorCode::limit_exceeded, lines_.number, "more than " + std::to_string(limits_.max_frames) + " frames");
    if (!lines_.next_nonempty(tokens_, raw_)) return fail(ErrorCode::syntax, lines_.number, "expected Frame Time:");
    joined.clear();
    for (const auto& t : tokens_) joined += t + " ";
    if (!parse_labelled(joined, "frame time", frame_time) || !(frame_time > 0))
      return fail(ErrorCode::syntax, lines_.number, "expected 'Frame Time: <seconds>' (> 0)");
    clip_.frames = static_cast<uint64_t>(frames);
    clip_.frame_time = frame_time;
    const uint64_t values = clip_.frames * clip_.channel_count;  // both bounded: no overflow
    if (values > limits_.max_values)
      return fail(ErrorCode::limit_exceeded, lines_.number, "Frames * channels exceeds " + std::to_string(limits_.max_values));
    clip_.motion.reserve(values);
    uint64_t read = 0;
    while (lines_.next(tokens_, raw_)) {
      if (tokens_.empty()) continue;
      if (read == clip_.frames)
        return fail(ErrorCode::count_mismatch, lines_.number, "more motion lines than Frames: " + std::to_string(clip_.frames));
      if (tokens_.size() != clip_.channel_count)
        return fail(ErrorCode::count_mismatch, lines_.number, "motion line has " + std::to_string(tokens_.size()) +
                    " values, the hierarchy has " + std::to_string(clip_.channel_count) + " channels");
      for (const auto& t : tokens_) {
        double v;
        if (!parse_double(t, v)) return fail(ErrorCode::bad_number, lines_.number, "bad number '" + t + "'");
        clip_.motion.push_back(static_cast<float>(v));
      }
      ++read;
    }
    if (read != clip_.frames)
      return fail(ErrorCode::count_mismatch, lines_.number, "Frames: " + std::to_string(clip_.frames) +
                  " but " + std::to_string(read) + " motion lines");
    return Error{};
  }

  // "<label>: <number>" case-insensitively, whitespace around the colon optional.
  static bool parse_labelled(const std::string& line, const char* label, double& out) {
    std::string lower(line);
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const std::string want = label;
    if (lower.compare(0, want.size(), want) != 0) return false;
    size_t at = want.size();
    while (at < lower.size() && lower[at] == ' ') ++at;
    if (at >= lower.size() || lower[at] != ':') return false;
    std::istringstream rest(line.substr(at + 1));
    std::string number, extra;
    if (!(rest >> number) || (rest >> extra)) return false;
    return parse_double(number, out);
  }

  Lines lines_;
  Clip& clip_;
  const ParseLimits& limits_;
  std::vector<std::string> tokens_;
  std::string raw_;
};

}  // namespace

std::string Error::to_string() const {
  return line > 0 ? "line " + std::to_string(line) + ": " + message : message;
}

Error parse(const std::string& text, Clip& out, const ParseLimits& limits) {
  out = Clip{};
  Parser parser(text, out, limits);
  Error e = parser.run();
  if (!e.ok()) out = Clip{};
  return e;
}

Error load(const std::string& path, Clip& out, const ParseLimits& limits) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(ErrorCode::io, 0, "cannot open '" + path + "'");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return fail(ErrorCode::io, 0, "cannot read '" + path + "'");
  return parse(buffer.str(), out, limits);
}

void forward_kinematics(const Clip& clip, uint64_t frame, std::vector<double>& positions,
                        std::vector<double>& rotations) {
  const size_t n = clip.nodes.size();
  positions.assign(3 * n, 0.0);
  rotations.assign(4 * n, 0.0);
  std::vector<glm::dquat> world(n);
  std::vector<glm::dvec3> pos(n);
  const float* values = clip.motion.data() + frame * clip.channel_count;
  for (size_t i = 0; i < n; ++i) {
    const Node& node = clip.nodes[i];
    glm::dvec3 t(node.offset[0], node.offset[1], node.offset[2]);
    glm::dquat r(1, 0, 0, 0);
    for (size_t c = 0; c < node.channels.size(); ++c) {
      const double v = values[node.first_channel + c];
      const int axis = static_cast<int>(node.channels[c]) % 3;
      if (node.channels[c] <= Channel::z_position) {
        t[axis] += v;
      } else {
        glm::dvec3 a(0.0);
        a[axis] = 1.0;
        r = r * glm::angleAxis(glm::radians(v), a);  // listed order, column vectors
      }
    }
    if (node.parent < 0) {
      world[i] = r;
      pos[i] = t;
    } else {
      world[i] = world[node.parent] * r;
      pos[i] = pos[node.parent] + world[node.parent] * t;
    }
    positions[3 * i] = pos[i].x; positions[3 * i + 1] = pos[i].y; positions[3 * i + 2] = pos[i].z;
    rotations[4 * i] = world[i].x; rotations[4 * i + 1] = world[i].y;
    rotations[4 * i + 2] = world[i].z; rotations[4 * i + 3] = world[i].w;
  }
}

}  // namespace bvh
}  // namespace tools
}  // namespace rigstream
