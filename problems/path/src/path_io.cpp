#include "slp/path/path_io.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>

#include "slp/path/orientation.h"

namespace slp::path {
namespace {

using nlohmann::json;

constexpr double kDegree = std::numbers::pi / 180.0;

// The number in a file's angle unit that ParsePath reads back (value *
// scale) to exactly `internal`: of the doubles within 8 ulps of internal /
// scale that do, the one with the shortest decimal form (15 rather than
// 14.999999999999998), then the nearest; none if no double there does.
std::optional<double> ExactInUnit(double internal, double scale) {
  const double first = internal / scale;
  std::optional<double> best;
  int best_length = 0;
  const auto consider = [&](double v) {
    if (v * scale != internal) return;
    char text[32];
    const auto result = std::to_chars(text, text + sizeof text, v);
    const int length = static_cast<int>(result.ptr - text);
    if (!best || length < best_length) {
      best = v;
      best_length = length;
    }
  };
  consider(first);
  double below = first, above = first;
  for (int k = 0; k < 8; ++k) {  // nearer candidates first: ties keep them
    above = std::nextafter(above, std::numeric_limits<double>::infinity());
    below = std::nextafter(below, -std::numeric_limits<double>::infinity());
    consider(above);
    consider(below);
  }
  return best;
}

std::string FormatNumber(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

std::string Child(const std::string& parent, std::string_view key) {
  if (parent.empty()) return std::string(key);
  return parent + "." + std::string(key);
}

std::string Index(const std::string& parent, std::size_t i) {
  return parent + "[" + std::to_string(i) + "]";
}

// Keeps what() on one line whatever the message contains.
std::string OneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

[[noreturn]] void Fail(const std::string& field, const std::string& message) {
  throw PathError(OneLine((field.empty() ? std::string("document") : field) +
                          ": " + message));
}

// ---- JSON text -> DOM, remembering where in the document we are --------
//
// nlohmann's DOM parser reports syntax errors and number overflow (1e400)
// by byte offset only; this SAX handler builds the same DOM while tracking
// the field path, so the error can name the field. It also rejects
// duplicate keys, which the DOM parser silently overwrites.
class LocatingBuilder : public nlohmann::json_sax<json> {
 public:
  json root;
  std::string error;  // Set when parsing stopped; already names the field.

  bool null() override { return Add(json(nullptr)); }
  bool boolean(bool value) override { return Add(json(value)); }
  bool number_integer(number_integer_t value) override {
    return Add(json(value));
  }
  bool number_unsigned(number_unsigned_t value) override {
    return Add(json(value));
  }
  bool number_float(number_float_t value, const string_t& /*text*/) override {
    return Add(json(value));
  }
  bool string(string_t& value) override { return Add(json(std::move(value))); }
  bool binary(binary_t& value) override {
    return Add(json::binary(std::move(value)));
  }
  bool start_object(std::size_t /*elements*/) override {
    json* value = Place(json::object());
    stack_.push_back({value, {}, false});
    return true;
  }
  bool key(string_t& name) override {
    Frame& frame = stack_.back();
    if (frame.value->contains(name)) {
      frame.has_key = false;
      error = Child(Path(), name) + ": duplicate key";
      return false;
    }
    frame.key = name;
    frame.has_key = true;
    return true;
  }
  bool end_object() override {
    stack_.pop_back();
    ValueDone();
    return true;
  }
  bool start_array(std::size_t /*elements*/) override {
    json* value = Place(json::array());
    stack_.push_back({value, {}, false});
    return true;
  }
  bool end_array() override {
    stack_.pop_back();
    ValueDone();
    return true;
  }
  bool parse_error(std::size_t /*position*/, const std::string& /*last_token*/,
                   const json::exception& ex) override {
    std::string message = ex.what();
    // Drop nlohmann's "[json.exception.parse_error.101] " tag.
    if (const auto close = message.find("] ");
        message.starts_with("[json.exception") && close != std::string::npos) {
      message.erase(0, close + 2);
    }
    const std::string where = Path();
    error = (where.empty() ? std::string() : where + ": ") + "JSON " + message;
    return false;
  }

 private:
  struct Frame {
    json* value;
    std::string key;
    bool has_key;
  };

  // The field currently being parsed, e.g. "waypoints[2].position[1]".
  // An enclosing array's open element is its last one; in the innermost
  // array the element being parsed is the next one.
  std::string Path() const {
    std::string path;
    for (std::size_t k = 0; k < stack_.size(); ++k) {
      const Frame& frame = stack_[k];
      if (frame.value->is_array()) {
        const std::size_t size = frame.value->size();
        const bool innermost = k + 1 == stack_.size();
        path = Index(path, innermost || size == 0 ? size : size - 1);
      } else if (frame.has_key) {
        path = Child(path, frame.key);
      }
    }
    return path;
  }

  // Inserts `value` at the current position and returns where it lives.
  // Containers on the stack are never moved: an array only grows after its
  // previous (closed) element, and object slots are map nodes.
  json* Place(json&& value) {
    if (stack_.empty()) {
      root = std::move(value);
      return &root;
    }
    json& parent = *stack_.back().value;
    if (parent.is_array()) {
      parent.push_back(std::move(value));
      return &parent.back();
    }
    json& slot = parent[stack_.back().key];
    slot = std::move(value);
    return &slot;
  }
  bool Add(json&& value) {
    Place(std::move(value));
    ValueDone();
    return true;
  }
  // Once a member's value is complete, an error no longer belongs to it.
  void ValueDone() {
    if (!stack_.empty()) stack_.back().has_key = false;
  }

  std::vector<Frame> stack_;
};

// ---- typed field access --------------------------------------------------

bool IgnoredKey(const std::string& key) {
  return key == "comment" || key.starts_with("_");
}

void CheckObject(const json& value, const std::string& field) {
  if (!value.is_object()) {
    Fail(field, std::string("expected an object, got ") + value.type_name());
  }
}

void CheckKeys(const json& object, const std::string& field,
               std::initializer_list<std::string_view> allowed) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    const std::string& key = it.key();
    if (IgnoredKey(key)) continue;
    bool known = false;
    for (std::string_view name : allowed) known = known || key == name;
    if (!known) Fail(Child(field, key), "unknown field");
  }
}

const json& Require(const json& object, std::string_view key,
                    const std::string& field) {
  const auto it = object.find(key);
  if (it == object.end()) Fail(Child(field, key), "missing");
  return *it;
}

double Number(const json& value, const std::string& field) {
  if (!value.is_number()) {
    Fail(field, std::string("expected a number, got ") + value.type_name());
  }
  const double number = value.get<double>();
  if (!std::isfinite(number)) Fail(field, "not a finite number");
  return number;
}

double Positive(const json& value, const std::string& field) {
  const double number = Number(value, field);
  if (!(number > 0.0)) {
    Fail(field, "must be positive, got " + FormatNumber(number));
  }
  return number;
}

const json& Array(const json& value, const std::string& field,
                  std::size_t length, std::string_view what) {
  if (!value.is_array()) {
    Fail(field, "expected an array of " + std::string(what) + ", got " +
                    value.type_name());
  }
  if (value.size() != length) {
    Fail(field, "expected " + std::to_string(length) + " " +
                    std::string(what) + ", got " +
                    std::to_string(value.size()));
  }
  return value;
}

Eigen::Vector3d Vector3(const json& value, const std::string& field) {
  Array(value, field, 3, "numbers");
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = Number(value[k], Index(field, k));
  return v;
}

// A number applied to every entry, or an array of exactly `length`.
std::vector<double> PositiveTimes(const json& value, const std::string& field,
                                  std::size_t length, std::string_view what) {
  if (value.is_number()) {
    return std::vector<double>(length, Positive(value, field));
  }
  if (!value.is_array()) {
    Fail(field, "expected a number or an array of " + std::string(what) +
                    ", got " + value.type_name());
  }
  Array(value, field, length, what);
  std::vector<double> times(length);
  for (std::size_t k = 0; k < length; ++k) {
    times[k] = Positive(value[k], Index(field, k));
  }
  return times;
}

Eigen::Quaterniond ParseOrientation(const json& value,
                                    const std::string& field,
                                    double angle_scale) {
  CheckObject(value, field);
  CheckKeys(value, field, {"matrix", "quaternion", "euler_zxz"});
  int forms = 0;
  for (const char* key : {"matrix", "quaternion", "euler_zxz"}) {
    forms += value.contains(key) ? 1 : 0;
  }
  if (forms != 1) {
    Fail(field, "expected exactly one of \"matrix\", \"quaternion\", "
                "\"euler_zxz\", got " + std::to_string(forms));
  }
  if (value.contains("matrix")) {
    const std::string sub = Child(field, "matrix");
    const json& rows = Array(value["matrix"], sub, 3, "rows");
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r) {
      const Eigen::Vector3d row = Vector3(rows[r], Index(sub, r));
      m.row(r) = row.transpose();
    }
    try {
      return QuaternionFromMatrix(m);
    } catch (const PathError& e) {
      Fail(sub, e.what());
    }
  }
  if (value.contains("quaternion")) {
    const std::string sub = Child(field, "quaternion");
    const json& q = Array(value["quaternion"], sub, 4, "numbers [w, x, y, z]");
    double c[4];
    for (int k = 0; k < 4; ++k) c[k] = Number(q[k], Index(sub, k));
    try {
      return QuaternionFromWxyz(c[0], c[1], c[2], c[3]);
    } catch (const PathError& e) {
      Fail(sub, e.what());
    }
  }
  const std::string sub = Child(field, "euler_zxz");
  const Eigen::Vector3d euler = Vector3(value["euler_zxz"], sub) * angle_scale;
  return Eigen::Quaterniond(RotationFromEulerZXZ(euler[0], euler[1], euler[2]))
      .normalized();
}

}  // namespace

// ---- PathSpec invariants ---------------------------------------------------

void ValidatePathSpec(const PathSpec& spec) {
  const std::size_t corners = spec.positions.size();
  if (corners < 2) {
    Fail("PathSpec.positions", "need at least 2 corners, got " +
                                   std::to_string(corners));
  }
  const std::size_t m = corners - 1;
  for (std::size_t i = 0; i < corners; ++i) {
    if (!spec.positions[i].allFinite()) {
      Fail(Index("PathSpec.positions", i), "not finite");
    }
  }
  if (spec.axes.size() != m) {
    Fail("PathSpec.axes", "expected " + std::to_string(m) + " axes, got " +
                              std::to_string(spec.axes.size()));
  }
  if (spec.angles.size() != m) {
    Fail("PathSpec.angles", "expected " + std::to_string(m) +
                                " angles, got " +
                                std::to_string(spec.angles.size()));
  }
  if (!spec.orientations.empty() && spec.orientations.size() != corners) {
    Fail("PathSpec.orientations",
         "expected " + std::to_string(corners) + " (or none), got " +
             std::to_string(spec.orientations.size()));
  }
  for (std::size_t i = 0; i < m; ++i) {
    const double norm = spec.axes[i].norm();
    if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-9) {
      Fail(Index("PathSpec.axes", i),
           "not a unit vector (norm " + FormatNumber(norm) + ")");
    }
    if (!std::isfinite(spec.angles[i]) || spec.angles[i] < 0.0) {
      Fail(Index("PathSpec.angles", i),
           "must be finite and >= 0, got " + FormatNumber(spec.angles[i]));
    }
    if (spec.positions[i + 1] == spec.positions[i] && spec.angles[i] == 0.0) {
      Fail(Index("PathSpec.positions", i + 1),
           "equals the previous corner and the angle is zero (segment " +
               std::to_string(i + 1) + " has zero length and zero angle)");
    }
  }
  const auto check_limit = [](double value, const char* field) {
    if (!std::isfinite(value) || !(value > 0.0)) {
      Fail(field, "must be positive and finite, got " + FormatNumber(value));
    }
  };
  check_limit(spec.limits.linear_velocity, "PathSpec.limits.linear_velocity");
  check_limit(spec.limits.linear_acceleration,
              "PathSpec.limits.linear_acceleration");
  check_limit(spec.limits.angular_velocity, "PathSpec.limits.angular_velocity");
  check_limit(spec.limits.angular_acceleration,
              "PathSpec.limits.angular_acceleration");
  if (!std::isfinite(spec.blend_ratio) || !(spec.blend_ratio >= 2.0)) {
    Fail("PathSpec.blend_ratio",
         "must be >= 2, got " + FormatNumber(spec.blend_ratio));
  }
  if (spec.initial) {
    const Schedule& s = *spec.initial;
    if (s.segment_times.size() != m) {
      Fail("PathSpec.initial.segment_times",
           "expected " + std::to_string(m) + " entries, got " +
               std::to_string(s.segment_times.size()));
    }
    if (s.blend_half_times.size() != corners) {
      Fail("PathSpec.initial.blend_half_times",
           "expected " + std::to_string(corners) + " entries, got " +
               std::to_string(s.blend_half_times.size()));
    }
    for (std::size_t i = 0; i < m; ++i) {
      if (!std::isfinite(s.segment_times[i]) || !(s.segment_times[i] > 0.0)) {
        Fail(Index("PathSpec.initial.segment_times", i), "must be positive");
      }
    }
    for (std::size_t j = 0; j < corners; ++j) {
      if (!std::isfinite(s.blend_half_times[j]) ||
          !(s.blend_half_times[j] > 0.0)) {
        Fail(Index("PathSpec.initial.blend_half_times", j),
             "must be positive");
      }
    }
  }
}

// ---- JSON -> PathSpec -------------------------------------------------------

PathSpec ParsePath(const json& document) {
  CheckObject(document, "");
  CheckKeys(document, "",
            {"name", "angle_unit", "limits", "blend_ratio", "waypoints",
             "rotations", "initial"});
  PathSpec spec;

  if (const auto it = document.find("name"); it != document.end()) {
    if (!it->is_string()) {
      Fail("name", std::string("expected a string, got ") + it->type_name());
    }
    spec.name = it->get<std::string>();
  }

  const json& unit = Require(document, "angle_unit", "");
  if (!unit.is_string()) {
    Fail("angle_unit",
         std::string("expected \"deg\" or \"rad\", got ") + unit.type_name());
  }
  spec.angle_unit = unit.get<std::string>();
  double angle_scale = 1.0;
  if (spec.angle_unit == "deg") {
    angle_scale = kDegree;
  } else if (spec.angle_unit != "rad") {
    Fail("angle_unit", "unknown unit \"" + spec.angle_unit +
                           "\" (expected \"deg\" or \"rad\")");
  }

  const json& limits = Require(document, "limits", "");
  CheckObject(limits, "limits");
  CheckKeys(limits, "limits",
            {"linear_velocity", "linear_acceleration", "angular_velocity",
             "angular_acceleration"});
  spec.limits.linear_velocity = Positive(
      Require(limits, "linear_velocity", "limits"), "limits.linear_velocity");
  spec.limits.linear_acceleration =
      Positive(Require(limits, "linear_acceleration", "limits"),
               "limits.linear_acceleration");
  spec.limits.angular_velocity =
      Positive(Require(limits, "angular_velocity", "limits"),
               "limits.angular_velocity") *
      angle_scale;
  spec.limits.angular_acceleration =
      Positive(Require(limits, "angular_acceleration", "limits"),
               "limits.angular_acceleration") *
      angle_scale;

  spec.blend_ratio =
      Number(Require(document, "blend_ratio", ""), "blend_ratio");
  if (!(spec.blend_ratio >= 2.0)) {
    Fail("blend_ratio",
         "must be >= 2, got " + FormatNumber(spec.blend_ratio));
  }

  const json& waypoints = Require(document, "waypoints", "");
  if (!waypoints.is_array()) {
    Fail("waypoints",
         std::string("expected an array, got ") + waypoints.type_name());
  }
  if (waypoints.size() < 2) {
    Fail("waypoints", "need at least 2 waypoints, got " +
                          std::to_string(waypoints.size()));
  }
  const std::size_t corners = waypoints.size();
  const std::size_t m = corners - 1;
  spec.positions.reserve(corners);
  std::size_t with_orientation = 0;
  std::size_t first_with = corners;
  std::size_t first_without = corners;
  for (std::size_t i = 0; i < corners; ++i) {
    const std::string field = Index("waypoints", i);
    const json& waypoint = waypoints[i];
    CheckObject(waypoint, field);
    CheckKeys(waypoint, field, {"position", "orientation"});
    spec.positions.push_back(
        Vector3(Require(waypoint, "position", field), Child(field, "position")));
    if (waypoint.contains("orientation")) {
      ++with_orientation;
      if (first_with == corners) first_with = i;
    } else if (first_without == corners) {
      first_without = i;
    }
  }

  const bool has_rotations = document.contains("rotations");
  if (has_rotations && with_orientation > 0) {
    Fail(Child(Index("waypoints", first_with), "orientation"),
         "given together with \"rotations\" (use one or the other)");
  }
  if (with_orientation > 0 && with_orientation < corners) {
    Fail(Child(Index("waypoints", first_without), "orientation"),
         "missing (give an orientation on every waypoint or on none)");
  }

  if (has_rotations) {
    const json& rotations = document["rotations"];
    if (!rotations.is_array()) {
      Fail("rotations",
           std::string("expected an array, got ") + rotations.type_name());
    }
    if (rotations.size() != m) {
      Fail("rotations", "expected " + std::to_string(m) +
                            " entries (one per segment), got " +
                            std::to_string(rotations.size()));
    }
    spec.axes.reserve(m);
    spec.angles.reserve(m);
    Eigen::Vector3d previous_axis = Eigen::Vector3d::UnitZ();
    for (std::size_t i = 0; i < m; ++i) {
      const std::string field = Index("rotations", i);
      const json& rotation = rotations[i];
      CheckObject(rotation, field);
      CheckKeys(rotation, field, {"axis", "angle"});
      Eigen::Vector3d axis =
          Vector3(Require(rotation, "axis", field), Child(field, "axis"));
      double angle =
          Number(Require(rotation, "angle", field), Child(field, "angle")) *
          angle_scale;
      if (!std::isfinite(angle)) Fail(Child(field, "angle"), "not finite");
      const double norm = axis.norm();
      if (!std::isfinite(norm)) Fail(Child(field, "axis"), "too large");
      if (std::abs(norm - 1.0) <= kUnitNormTolerance) {
        // Unit already, to rounding: kept as written, so that a written
        // spec reads back bit for bit (dividing by a norm of 1 - 1e-16
        // moved a third of a generated path's axes by an ulp).
      } else if (norm > 0.0) {
        axis /= norm;
      } else if (angle != 0.0) {
        Fail(Child(field, "axis"), "zero axis with a nonzero angle");
      } else {
        // A zero turn has no axis; keep the previous one so that R_{i+1}
        // (which is zero anyway) and any plotting stay smooth.
        axis = previous_axis;
      }
      if (angle < 0.0) {
        angle = -angle;
        axis = -axis;
      }
      spec.axes.push_back(axis);
      spec.angles.push_back(angle);
      previous_axis = axis;
    }
    spec.orientations = ComposeOrientations(spec.axes, spec.angles);
  } else if (with_orientation == corners) {
    spec.orientations.reserve(corners);
    for (std::size_t i = 0; i < corners; ++i) {
      const std::string field = Child(Index("waypoints", i), "orientation");
      spec.orientations.push_back(
          ParseOrientation(waypoints[i]["orientation"], field, angle_scale));
    }
    AxesAnglesFromOrientations(spec.orientations, spec.axes, spec.angles);
  } else {
    // No orientation data at all: a pure translation.
    spec.axes.assign(m, Eigen::Vector3d::UnitZ());
    spec.angles.assign(m, 0.0);
    spec.orientations.assign(corners, Eigen::Quaterniond::Identity());
  }

  for (std::size_t i = 1; i < corners; ++i) {
    if (spec.positions[i] == spec.positions[i - 1] &&
        spec.angles[i - 1] == 0.0) {
      Fail(Child(Index("waypoints", i), "position"),
           "equals waypoints[" + std::to_string(i - 1) +
               "].position and the rotation between them is zero (segment " +
               std::to_string(i) + " has zero length and zero angle)");
    }
  }

  if (const auto it = document.find("initial"); it != document.end()) {
    const json& initial = *it;
    CheckObject(initial, "initial");
    CheckKeys(initial, "initial", {"segment_times", "blend_half_times"});
    Schedule schedule;
    schedule.segment_times =
        PositiveTimes(Require(initial, "segment_times", "initial"),
                      "initial.segment_times", m, "segment times");
    schedule.blend_half_times =
        PositiveTimes(Require(initial, "blend_half_times", "initial"),
                      "initial.blend_half_times", corners, "blend half-times");
    spec.initial = std::move(schedule);
  }

  ValidatePathSpec(spec);
  return spec;
}

PathSpec ParsePathText(std::string_view text, std::string_view source) {
  const std::string prefix =
      source.empty() ? std::string() : std::string(source) + ": ";
  LocatingBuilder builder;
  bool parsed = false;
  try {
    parsed = json::sax_parse(text, &builder);
  } catch (const json::exception& e) {
    // sax_parse reports through parse_error(); this is only a safety net.
    throw PathError(OneLine(prefix + "JSON " + e.what()));
  }
  if (!parsed) {
    throw PathError(OneLine(
        prefix + (builder.error.empty() ? "JSON parse error" : builder.error)));
  }
  try {
    return ParsePath(builder.root);
  } catch (const PathError& e) {
    throw PathError(prefix + e.what());
  }
}

PathSpec ReadPathFile(const std::string& filename) {
  std::ifstream in(filename, std::ios::binary);
  if (!in) throw PathError(OneLine(filename + ": cannot open file"));
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) throw PathError(OneLine(filename + ": read error"));
  return ParsePathText(contents.str(), filename);
}

// ---- PathSpec -> JSON -------------------------------------------------------

json ToJson(const PathSpec& spec) {
  const std::size_t corners = spec.positions.size();
  const std::size_t m = corners == 0 ? 0 : corners - 1;

  // "rotations" reproduce the spec exactly when the composition starts at
  // the identity (always so for files that used "rotations"); otherwise
  // only per-waypoint orientations keep Omega^0.
  bool starts_at_identity = true;
  if (!spec.orientations.empty()) {
    const Eigen::Quaterniond& q0 = spec.orientations.front();
    starts_at_identity = q0.vec().norm() <= 1e-15 && q0.w() > 0.0;
  }
  const bool write_rotations =
      starts_at_identity || spec.orientations.size() != corners;

  // Degrees when the spec came in degrees and every angle written has a
  // number in degrees that reads back to it exactly (ExactInUnit); radians
  // otherwise, which always read back exactly. So a written spec reads back
  // bit for bit, and a generated path plans as the file written from it.
  bool degrees = spec.angle_unit == "deg";
  if (degrees) {
    degrees = ExactInUnit(spec.limits.angular_velocity, kDegree).has_value() &&
              ExactInUnit(spec.limits.angular_acceleration, kDegree).has_value();
    for (std::size_t i = 0; write_rotations && degrees && i < m && i < spec.angles.size(); ++i)
      degrees = ExactInUnit(spec.angles[i], kDegree).has_value();
  }
  const auto in_unit = [&](double internal) {
    return degrees ? ExactInUnit(internal, kDegree).value_or(internal / kDegree) : internal;
  };

  json document = json::object();
  document["name"] = spec.name;
  document["angle_unit"] = degrees ? "deg" : "rad";
  document["limits"] = {
      {"linear_velocity", spec.limits.linear_velocity},
      {"linear_acceleration", spec.limits.linear_acceleration},
      {"angular_velocity", in_unit(spec.limits.angular_velocity)},
      {"angular_acceleration", in_unit(spec.limits.angular_acceleration)}};
  document["blend_ratio"] = spec.blend_ratio;

  json waypoints = json::array();
  for (std::size_t i = 0; i < corners; ++i) {
    const Eigen::Vector3d& p = spec.positions[i];
    json waypoint = {{"position", {p.x(), p.y(), p.z()}}};
    if (!write_rotations) {
      const Eigen::Quaterniond& q = spec.orientations[i];
      waypoint["orientation"] = {{"quaternion", {q.w(), q.x(), q.y(), q.z()}}};
    }
    waypoints.push_back(std::move(waypoint));
  }
  document["waypoints"] = std::move(waypoints);

  if (write_rotations) {
    json rotations = json::array();
    for (std::size_t i = 0; i < m && i < spec.axes.size(); ++i) {
      const Eigen::Vector3d& axis = spec.axes[i];
      rotations.push_back({{"axis", {axis.x(), axis.y(), axis.z()}},
                           {"angle", in_unit(spec.angles[i])}});
    }
    document["rotations"] = std::move(rotations);
  }

  if (spec.initial) {
    document["initial"] = {
        {"segment_times", spec.initial->segment_times},
        {"blend_half_times", spec.initial->blend_half_times}};
  }
  return document;
}

void WritePathFile(const PathSpec& spec, const std::string& filename) {
  std::ofstream out(filename, std::ios::binary | std::ios::trunc);
  if (!out) throw PathError(OneLine(filename + ": cannot open for writing"));
  out << ToJson(spec).dump(2) << '\n';
  out.flush();
  if (!out) throw PathError(OneLine(filename + ": write error"));
}

}  // namespace slp::path
