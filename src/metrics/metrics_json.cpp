// metrics_json() (rigstream/metrics.h): the JSON report of `rigstream metrics` and of the C ABI's
// rs_metrics_json, written here once so both print the same bytes.
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "rigstream/metrics.h"

namespace rigstream {
namespace {

// The shortest significand (as digits, no point) and decimal exponent of a finite, non-zero
// |value| that parse back to it: the correctly rounded p-digit form for the smallest p that
// round-trips, which is the digit string std::to_chars picks. A double has more than 15
// significant digits, so when some p <= 15 round-trips, the 15-digit rounding is that form
// followed by zeros: one try at 15 digits (zeros stripped) stands for p = 1..15, then 16, 17.
// Subnormals have fewer significant bits: there every p is tried.
void shortest_digits(double value, std::string& digits, int& exponent) {
  char text[40];
  int precision = value < DBL_MIN ? 0 : 14;  // digits after the point of %e (15 significant)
  for (; precision < 16; ++precision) {
    std::snprintf(text, sizeof text, "%.*e", precision, value);
    if (std::strtod(text, nullptr) == value) break;
  }
  if (precision == 16) std::snprintf(text, sizeof text, "%.*e", precision, value);
  digits.clear();
  const char* c = text;
  for (; *c != 'e'; ++c) {
    if (*c >= '0' && *c <= '9') digits += *c;
  }
  while (digits.size() > 1 && digits.back() == '0') digits.pop_back();
  exponent = std::atoi(c + 1);
}

// An integral double's exact digits: in fixed notation to_chars breaks the tie between
// "shortest digits then zeros" and the exact integer (same length) for the exact one.
std::string exact_integer(double value) {
  char text[400];  // DBL_MAX has 309 digits
  std::snprintf(text, sizeof text, "%.0f", value);
  return text;
}

}  // namespace

// std::to_chars(double) without a format: fixed or scientific, whichever is shorter (fixed on a
// tie); the exponent has a sign and at least two digits, as printf's %e; integers in fixed
// notation exactly.
void append_json_number(std::string& out, double value) {
  if (std::isnan(value)) {
    out += "\"NaN\"";
    return;
  }
  if (std::isinf(value)) {
    out += value > 0 ? "\"Infinity\"" : "\"-Infinity\"";
    return;
  }
  if (std::signbit(value)) out += '-';
  value = std::fabs(value);
  if (value == 0) {
    out += '0';
    return;
  }
  std::string digits;
  int e = 0;
  shortest_digits(value, digits, e);
  const int n = static_cast<int>(digits.size());
  std::string fixed;
  if (e >= n - 1) fixed = exact_integer(value);
  else if (e >= 0) fixed = digits.substr(0, static_cast<size_t>(e + 1)) + '.' + digits.substr(static_cast<size_t>(e + 1));
  else fixed = "0." + std::string(static_cast<size_t>(-e - 1), '0') + digits;
  char exponent[16];  // a double's exponent has at most 3 digits; room for any int
  std::snprintf(exponent, sizeof exponent, "e%c%02d", e < 0 ? '-' : '+', e < 0 ? -e : e);
  std::string scientific = digits.substr(0, 1);
  if (n > 1) scientific += '.' + digits.substr(1);
  scientific += exponent;
  out += scientific.size() < fixed.size() ? scientific : fixed;
}

// A JSON string literal: quote, backslash and control characters escaped, other bytes as is.
void append_json_string(std::string& out, std::string_view text) {
  static const char kHex[] = "0123456789abcdef";
  out += '"';
  for (char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (byte < 0x20) {
          out += "\\u00";
          out += kHex[byte >> 4];
          out += kHex[byte & 15];
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

namespace {

void append_number(std::string& out, double value) { append_json_number(out, value); }


void number(std::string& out, const char* key, double value) {
  out += '"';
  out += key;
  out += "\":";
  append_number(out, value);
}

void text(std::string& out, const char* key, const std::string& value) {
  out += '"';
  out += key;
  out += "\":";
  append_json_string(out, value);
}

void pair(std::string& out, double a, double b) {
  out += '[';
  append_number(out, a);
  out += ',';
  append_number(out, b);
  out += ']';
}

void bands(std::string& out, const char* key, const double (&values)[kSpeedBandCount]) {
  out += '"';
  out += key;
  out += "\":{";
  for (int b = 0; b < kSpeedBandCount; ++b) {
    if (b) out += ',';
    number(out, speed_band_name(b), values[b]);
  }
  out += '}';
}

void ball_or_player(std::string& out, const MotionMetrics& m, const RigMetrics& r) {
  if (r.is_ball) {
    out += ",\"nearest\":";
    if (r.nearest_rig < 0) out += "null";
    else append_json_string(out, m.rig(static_cast<size_t>(r.nearest_rig)).id);
    out += ',', number(out, "nearestDistance", r.nearest_rig < 0 ? 0 : r.nearest_distance);
  } else {
    out += ',', number(out, "possessionSeconds", r.possession_seconds);
  }
}

void rig_json(std::string& out, const MotionMetrics& m, const RigMetrics& r) {
  out += '{';
  text(out, "id", r.id);
  out += ",\"team\":";
  if (r.team.empty()) out += "null";
  else append_json_string(out, r.team);
  out += ',';
  text(out, "type", r.type);
  out += ',', number(out, "distance", r.distance);
  out += ',', number(out, "topSpeed", r.top_speed);
  out += ',', number(out, "speed", r.speed);
  out += ',', number(out, "lastFrame", r.frames ? static_cast<double>(r.last_frame) : -1);
  out += ',', number(out, "sprints", r.sprints);
  out += ',', bands(out, "bands", r.band_distance);
  out += ',', bands(out, "bandSeconds", r.band_seconds);
  out += ',', number(out, "accelerations", r.accelerations);
  out += ',', number(out, "decelerations", r.decelerations);
  out += ',', number(out, "seconds", static_cast<double>(r.frames) / m.fps());
  out += ',', number(out, "glitches", static_cast<double>(r.glitches));
  ball_or_player(out, m, r);
  out += '}';
}

void team_json(std::string& out, const TeamMetrics& t) {
  out += '{';
  text(out, "id", t.id);
  out += ',', number(out, "players", t.players);
  out += ",\"centroid\":", pair(out, t.centroid[0], t.centroid[1]);
  out += ',', number(out, "width", t.width);
  out += ',', number(out, "depth", t.depth);
  out += ',', number(out, "meanDistance", t.mean_distance);
  out += ",\"average\":{";
  number(out, "width", t.average_width);
  out += ',', number(out, "depth", t.average_depth);
  out += ',', number(out, "meanDistance", t.average_mean_distance);
  out += "}}";
}

void heatmap_json(std::string& out, const MotionMetrics& m, size_t index) {
  const HeatmapView v = m.heatmap(index);
  out += ",\n\"heatmap\":{";
  text(out, "rig", m.rig(index).id);
  out += ',', number(out, "cell", v.cell);
  out += ",\"min\":", pair(out, v.min_x, v.min_z);
  out += ',', number(out, "nx", v.nx);
  out += ',', number(out, "nz", v.nz);
  out += ',', number(out, "outsideSeconds", static_cast<double>(v.outside) / m.fps());
  out += ",\"seconds\":[";
  for (uint32_t j = 0; j < v.nz; ++j) {
    out += j ? ",\n[" : "\n[";
    for (uint32_t i = 0; i < v.nx; ++i) {
      if (i) out += ',';
      append_number(out, static_cast<double>(v.at(i, j)) / m.fps());
    }
    out += ']';
  }
  out += "]}";
}

}  // namespace

std::string metrics_json(const MotionMetrics& m, const MetricsJsonOptions& options) {
  std::string out = "{";
  number(out, "fps", m.fps());
  out += ',', number(out, "frames", static_cast<double>(m.frames()));
  out += ",\"rigs\":[";
  for (size_t i = 0; i < m.rig_count(); ++i) {
    out += i ? ",\n" : "\n";
    rig_json(out, m, m.rig(i));
  }
  out += "],\n\"teams\":[";
  for (size_t i = 0; i < m.team_count(); ++i) {
    out += i ? ",\n" : "\n";
    team_json(out, m.team(i));
  }
  out += ']';
  const bool heatmap = options.heatmap_rig >= 0 && static_cast<size_t>(options.heatmap_rig) < m.rig_count();
  if (heatmap) heatmap_json(out, m, static_cast<size_t>(options.heatmap_rig));
  return out + "}\n";
}

}  // namespace rigstream
