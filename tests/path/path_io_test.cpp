// Path files: the paper's example, every rejected input, and round trips.
#include "slp/path/path_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>

#include "slp/path/generator.h"
#include "slp/path/orientation.h"

namespace slp::path {
namespace {

using nlohmann::json;

constexpr double kDeg = std::numbers::pi / 180.0;

std::string ExamplePath() {
  return std::string(SLP_SOURCE_DIR) + "/problems/path/examples/luh-lin-1981.json";
}

json ExampleJson() {
  std::ifstream in(ExamplePath());
  return json::parse(in);
}

std::string TempFile(const std::string& name) {
  return (std::filesystem::path(testing::TempDir()) / name).string();
}

// Expects ParsePath(document) to throw a one-line PathError that starts
// with `field` + ": " and contains `detail`.
void ExpectError(const json& document, const std::string& field,
                 const std::string& detail = "") {
  try {
    (void)ParsePath(document);
    ADD_FAILURE() << "accepted; expected an error on " << field;
  } catch (const PathError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_TRUE(what.starts_with(field + ": ")) << what;
    EXPECT_NE(what.find(detail), std::string::npos) << what;
  }
}

void ExpectTextError(const std::string& text, const std::string& start,
                     const std::string& detail) {
  try {
    (void)ParsePathText(text);
    ADD_FAILURE() << "accepted: " << text;
  } catch (const PathError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_TRUE(what.starts_with(start)) << what;
    EXPECT_NE(what.find(detail), std::string::npos) << what;
  }
}

json Mutated(const std::function<void(json&)>& change) {
  json document = ExampleJson();
  change(document);
  return document;
}

// ---- the paper's example ----------------------------------------------------

TEST(PathIo, ReadsThePapersExample) {
  const PathSpec spec = ReadPathFile(ExamplePath());
  ASSERT_EQ(spec.num_segments(), 5);
  EXPECT_EQ(spec.name, "Luh & Lin 1981 example");
  EXPECT_EQ(spec.angle_unit, "deg");
  EXPECT_EQ(spec.limits.linear_velocity, 40.0);
  EXPECT_EQ(spec.limits.linear_acceleration, 20.0);
  EXPECT_NEAR(spec.limits.angular_velocity, 45 * kDeg, 1e-15);
  EXPECT_NEAR(spec.limits.angular_acceleration, 15 * kDeg, 1e-15);
  EXPECT_EQ(spec.blend_ratio, 4.0);

  const double expected_lengths[] = {30.0, std::sqrt(500.0), std::sqrt(981.0),
                                     60.0, std::sqrt(4371.0)};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR((spec.positions[i + 1] - spec.positions[i]).norm(),
                expected_lengths[i], 1e-12)
        << "D_" << i + 1;
  }
  const double expected_angles[] = {90, 30, 60, 0, 54.038};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(spec.angles[i], expected_angles[i] * kDeg, 1e-15);
    EXPECT_NEAR(spec.axes[i].norm(), 1.0, 1e-15);
  }
  EXPECT_NEAR(spec.angles[4] / kDeg, 54.038, 1e-12);
  // The printed axis (0.5547, 0.8321, 0) is (2,3,0)/sqrt(13) to 4 digits.
  EXPECT_LT((spec.axes[4] - Eigen::Vector3d(2, 3, 0).normalized()).norm(),
            1e-4);
  EXPECT_NE(spec.axes[4], Eigen::Vector3d(0.5547, 0.8321, 0));  // normalised
  EXPECT_EQ(spec.axes[0], Eigen::Vector3d::UnitX());

  // Orientations composed from the identity about hand axes.
  ASSERT_EQ(spec.orientations.size(), 6u);
  EXPECT_LT(spec.orientations[0].angularDistance(Eigen::Quaterniond::Identity()),
            1e-15);
  const Eigen::Quaterniond omega2 =
      Eigen::Quaterniond(Eigen::AngleAxisd(90 * kDeg, Eigen::Vector3d::UnitX())) *
      Eigen::Quaterniond(Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitY()));
  EXPECT_LT(spec.orientations[2].angularDistance(omega2), 1e-15);
  EXPECT_LT(spec.orientations[4].angularDistance(spec.orientations[3]), 1e-15);

  ASSERT_TRUE(spec.initial.has_value());
  EXPECT_EQ(spec.initial->segment_times, std::vector<double>(5, 8.0));
  EXPECT_EQ(spec.initial->blend_half_times, std::vector<double>(6, 1.0));
}

TEST(PathIo, OrientationFormsGiveTheSameTurns) {
  const PathSpec reference = ReadPathFile(ExamplePath());
  for (const char* form : {"matrix", "quaternion"}) {
    SCOPED_TRACE(form);
    json document = ExampleJson();
    document.erase("rotations");
    for (int i = 0; i <= 5; ++i) {
      const Eigen::Quaterniond& q = reference.orientations[i];
      json orientation;
      if (std::string(form) == "matrix") {
        const Eigen::Matrix3d r = q.toRotationMatrix();
        orientation["matrix"] = {{r(0, 0), r(0, 1), r(0, 2)},
                                 {r(1, 0), r(1, 1), r(1, 2)},
                                 {r(2, 0), r(2, 1), r(2, 2)}};
      } else {
        // Unnormalised on purpose.
        orientation["quaternion"] = {3 * q.w(), 3 * q.x(), 3 * q.y(),
                                     3 * q.z()};
      }
      document["waypoints"][i]["orientation"] = orientation;
    }
    const PathSpec spec = ParsePath(document);
    for (int i = 0; i < 5; ++i) {
      EXPECT_NEAR(spec.angles[i], reference.angles[i], 1e-14) << i;
      EXPECT_LT((spec.axes[i] - reference.axes[i]).norm(), 1e-14) << i;
    }
  }
  // Euler Z-X-Z in degrees: (0, 90, 0) is 90 deg about x; (0, 90, 30) then
  // turns 30 deg about the approach axis.
  json document = ExampleJson();
  document.erase("rotations");
  document["waypoints"] = json::array(
      {{{"position", {0, 0, 0}}, {"orientation", {{"euler_zxz", {0, 0, 0}}}}},
       {{"position", {1, 0, 0}}, {"orientation", {{"euler_zxz", {0, 90, 0}}}}},
       {{"position", {2, 0, 0}},
        {"orientation", {{"euler_zxz", {0, 90, 30}}}}}});
  document.erase("initial");
  const PathSpec spec = ParsePath(document);
  EXPECT_NEAR(spec.angles[0], 90 * kDeg, 1e-15);
  EXPECT_LT((spec.axes[0] - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  EXPECT_NEAR(spec.angles[1], 30 * kDeg, 1e-15);
  EXPECT_LT((spec.axes[1] - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
}

TEST(PathIo, RotationConventions) {
  // Negative angle flips the axis; zero axis is fine with a zero angle (the
  // previous axis is kept); a pure rotation in place is allowed.
  const json document = Mutated([](json& d) {
    d["rotations"][0] = {{"axis", {2, 0, 0}}, {"angle", -90}};
    d["rotations"][1] = {{"axis", {0, 0, 0}}, {"angle", 0}};
    d["waypoints"][3]["position"] = d["waypoints"][2]["position"];
  });
  const PathSpec spec = ParsePath(document);
  EXPECT_EQ(spec.axes[0], Eigen::Vector3d(-1, 0, 0));
  EXPECT_NEAR(spec.angles[0], 90 * kDeg, 1e-15);
  EXPECT_EQ(spec.axes[1], Eigen::Vector3d(-1, 0, 0));
  EXPECT_EQ(spec.angles[1], 0.0);

  // Radians, and no orientation data at all (pure translation).
  json plain = ExampleJson();
  plain.erase("rotations");
  plain["angle_unit"] = "rad";
  const PathSpec translation = ParsePath(plain);
  EXPECT_EQ(translation.limits.angular_velocity, 45.0);
  for (double angle : translation.angles) EXPECT_EQ(angle, 0.0);
}

// ---- rejected input ---------------------------------------------------------

TEST(PathIo, RejectsMalformedJson) {
  ExpectTextError("{\"name\": \"x\", ", "JSON parse error", "line 1");
  ExpectTextError("", "JSON parse error", "unexpected end of input");
  ExpectTextError("{\"waypoints\": [{\"position\": [1, 2,]}]}",
                  "waypoints[0].position[2]: JSON parse error", "syntax error");
  ExpectTextError("{\"limits\": {\"linear_velocity\": 1e400}}",
                  "limits.linear_velocity: JSON number overflow", "1e400");
  ExpectTextError("{\"waypoints\": [{\"position\": [1, -1e400, 0]}]}",
                  "waypoints[0].position[1]: JSON number overflow", "1e400");
  ExpectTextError("{\"limits\": {\"linear_velocity\": 1, \"linear_velocity\": 2}}",
                  "limits.linear_velocity: duplicate key", "");
  ExpectTextError("{\"a\": 1}\n{\"b\": 2}", "JSON parse error", "line 2");
  try {
    (void)ParsePathText("{", "some/file.json");
    ADD_FAILURE();
  } catch (const PathError& e) {
    EXPECT_TRUE(std::string(e.what()).starts_with("some/file.json: ")) << e.what();
  }
}

TEST(PathIo, RejectsMissingFields) {
  ExpectError(json::array({1}), "document", "expected an object");
  for (const char* key : {"angle_unit", "limits", "blend_ratio", "waypoints"}) {
    ExpectError(Mutated([&](json& d) { d.erase(key); }), key, "missing");
  }
  for (const char* key : {"linear_velocity", "linear_acceleration",
                          "angular_velocity", "angular_acceleration"}) {
    ExpectError(Mutated([&](json& d) { d["limits"].erase(key); }),
                std::string("limits.") + key, "missing");
  }
  ExpectError(Mutated([](json& d) { d["waypoints"][1].erase("position"); }),
              "waypoints[1].position", "missing");
  ExpectError(Mutated([](json& d) { d["rotations"][2].erase("angle"); }),
              "rotations[2].angle", "missing");
  ExpectError(Mutated([](json& d) { d["rotations"][2].erase("axis"); }),
              "rotations[2].axis", "missing");
  ExpectError(Mutated([](json& d) { d["initial"].erase("blend_half_times"); }),
              "initial.blend_half_times", "missing");
  ExpectError(Mutated([](json& d) { d["waypoints"][0]["positon"] = 1; }),
              "waypoints[0].positon", "unknown field");
  ExpectError(Mutated([](json& d) { d["rotation"] = json::array(); }),
              "rotation", "unknown field");
  // "comment" and "_..." are free.
  EXPECT_NO_THROW((void)ParsePath(Mutated([](json& d) {
    d["_note"] = 1;
    d["limits"]["comment"] = "cm/s";
  })));
  // "name" and "initial" are optional.
  EXPECT_NO_THROW((void)ParsePath(Mutated([](json& d) {
    d.erase("name");
    d.erase("initial");
  })));
}

TEST(PathIo, RejectsWrongTypes) {
  ExpectError(Mutated([](json& d) { d["blend_ratio"] = "4"; }), "blend_ratio",
              "expected a number, got string");
  ExpectError(Mutated([](json& d) { d["blend_ratio"] = true; }), "blend_ratio",
              "expected a number, got boolean");
  ExpectError(Mutated([](json& d) { d["name"] = 3; }), "name",
              "expected a string");
  ExpectError(Mutated([](json& d) { d["angle_unit"] = 1; }), "angle_unit",
              "expected \"deg\" or \"rad\"");
  ExpectError(Mutated([](json& d) { d["limits"] = json::array({1, 2, 3, 4}); }),
              "limits", "expected an object");
  ExpectError(Mutated([](json& d) { d["limits"]["angular_velocity"] = nullptr; }),
              "limits.angular_velocity", "expected a number, got null");
  ExpectError(Mutated([](json& d) { d["waypoints"] = json::object(); }),
              "waypoints", "expected an array");
  ExpectError(Mutated([](json& d) { d["waypoints"][2] = json::array({1, 2, 3}); }),
              "waypoints[2]", "expected an object");
  ExpectError(Mutated([](json& d) { d["waypoints"][2]["position"] = "abc"; }),
              "waypoints[2].position", "expected an array of numbers");
  ExpectError(Mutated([](json& d) { d["waypoints"][2]["position"][1] = "1"; }),
              "waypoints[2].position[1]", "expected a number");
  ExpectError(Mutated([](json& d) { d["rotations"] = json::object(); }),
              "rotations", "expected an array");
  ExpectError(Mutated([](json& d) { d["rotations"][0]["angle"] = "90"; }),
              "rotations[0].angle", "expected a number");
  ExpectError(Mutated([](json& d) { d["initial"] = 8; }), "initial",
              "expected an object");
  ExpectError(Mutated([](json& d) { d["initial"]["segment_times"] = "8"; }),
              "initial.segment_times", "expected a number or an array");
}

TEST(PathIo, RejectsWrongLengths) {
  ExpectError(Mutated([](json& d) { d["waypoints"][2]["position"] = {1, 2}; }),
              "waypoints[2].position", "expected 3 numbers, got 2");
  ExpectError(
      Mutated([](json& d) { d["waypoints"][2]["position"] = {1, 2, 3, 4}; }),
      "waypoints[2].position", "expected 3 numbers, got 4");
  ExpectError(Mutated([](json& d) { d["rotations"].erase(4); }), "rotations",
              "expected 5 entries (one per segment), got 4");
  ExpectError(Mutated([](json& d) {
                d["rotations"].push_back(d["rotations"][0]);
              }),
              "rotations", "got 6");
  ExpectError(Mutated([](json& d) { d["rotations"][1]["axis"] = {0, 1}; }),
              "rotations[1].axis", "expected 3 numbers");
  ExpectError(Mutated([](json& d) {
                d["initial"]["segment_times"] = {8, 8, 8, 8};
              }),
              "initial.segment_times", "expected 5 segment times, got 4");
  ExpectError(Mutated([](json& d) {
                d["initial"]["blend_half_times"] = {1, 1, 1, 1, 1};
              }),
              "initial.blend_half_times", "expected 6 blend half-times, got 5");
  ExpectError(Mutated([](json& d) {
                d["waypoints"] = json::array({d["waypoints"][0]});
                d["rotations"] = json::array();
                d.erase("initial");
              }),
              "waypoints", "need at least 2 waypoints, got 1");
  ExpectError(Mutated([](json& d) { d["waypoints"] = json::array(); }),
              "waypoints", "need at least 2 waypoints, got 0");
}

TEST(PathIo, RejectsNonFiniteNumbers) {
  const double inf = std::numeric_limits<double>::infinity();
  ExpectError(Mutated([&](json& d) { d["limits"]["linear_velocity"] = inf; }),
              "limits.linear_velocity", "not a finite number");
  ExpectError(Mutated([&](json& d) { d["waypoints"][3]["position"][0] = NAN; }),
              "waypoints[3].position[0]", "not a finite number");
  ExpectError(Mutated([&](json& d) { d["rotations"][1]["angle"] = -inf; }),
              "rotations[1].angle", "not a finite number");
  ExpectError(Mutated([&](json& d) { d["blend_ratio"] = NAN; }), "blend_ratio",
              "not a finite number");
  ExpectError(Mutated([&](json& d) { d["initial"]["blend_half_times"] = inf; }),
              "initial.blend_half_times", "not a finite number");
  // Finite in degrees, so finite in radians too; but an axis whose norm
  // overflows is caught.
  ExpectError(Mutated([&](json& d) {
                d["rotations"][1]["axis"] = {1e200, 1e200, 0};
              }),
              "rotations[1].axis", "too large");
}

TEST(PathIo, RejectsBadValues) {
  for (const char* key : {"linear_velocity", "linear_acceleration",
                          "angular_velocity", "angular_acceleration"}) {
    for (double value : {0.0, -1.0}) {
      ExpectError(Mutated([&](json& d) { d["limits"][key] = value; }),
                  std::string("limits.") + key, "must be positive");
    }
  }
  ExpectError(Mutated([](json& d) { d["blend_ratio"] = 1.5; }), "blend_ratio",
              "must be >= 2, got 1.5");
  EXPECT_NO_THROW((void)ParsePath(Mutated([](json& d) { d["blend_ratio"] = 2; })));
  ExpectError(Mutated([](json& d) { d["angle_unit"] = "grad"; }), "angle_unit",
              "unknown unit \"grad\"");
  ExpectError(Mutated([](json& d) { d["rotations"][1]["axis"] = {0, 0, 0}; }),
              "rotations[1].axis", "zero axis with a nonzero angle");
  // Segment 4 of the example has zero turn; give it zero length too.
  ExpectError(Mutated([](json& d) {
                d["waypoints"][4]["position"] = d["waypoints"][3]["position"];
              }),
              "waypoints[4].position",
              "segment 4 has zero length and zero angle");
  ExpectError(Mutated([](json& d) { d["initial"]["segment_times"] = 0; }),
              "initial.segment_times", "must be positive");
  ExpectError(Mutated([](json& d) {
                d["initial"]["blend_half_times"] = {1, 1, -1, 1, 1, 1};
              }),
              "initial.blend_half_times[2]", "must be positive, got -1");
  ExpectError(Mutated([](json& d) {
                d["initial"]["segment_times"] = {8, 8, 8, 0, 8};
              }),
              "initial.segment_times[3]", "must be positive");
}

json WithOrientations(const std::vector<json>& orientations) {
  json document = ExampleJson();
  document.erase("rotations");
  for (std::size_t i = 0; i < orientations.size(); ++i) {
    document["waypoints"][i]["orientation"] = orientations[i];
  }
  return document;
}

TEST(PathIo, RejectsBadOrientations) {
  const json identity = {{"quaternion", {1, 0, 0, 0}}};
  std::vector<json> six(6, identity);
  // Make every segment turn so that none is zero/zero.
  for (int i = 1; i < 6; ++i) six[i] = {{"euler_zxz", {10.0 * i, 0, 0}}};

  std::vector<json> zero_q = six;
  zero_q[3] = {{"quaternion", {0, 0, 0, 0}}};
  ExpectError(WithOrientations(zero_q), "waypoints[3].orientation.quaternion",
              "zero quaternion");
  try {
    (void)ParsePath(WithOrientations(zero_q));
  } catch (const PathError& e) {
    EXPECT_STREQ(e.what(), "waypoints[3].orientation.quaternion: zero quaternion");
  }

  std::vector<json> skew = six;
  skew[1] = {{"matrix", {{1, 0.01, 0}, {0, 1, 0}, {0, 0, 1}}}};
  ExpectError(WithOrientations(skew), "waypoints[1].orientation.matrix",
              "not orthonormal");
  std::vector<json> mirror = six;
  mirror[1] = {{"matrix", {{1, 0, 0}, {0, 1, 0}, {0, 0, -1}}}};
  ExpectError(WithOrientations(mirror), "waypoints[1].orientation.matrix",
              "reflection");
  std::vector<json> short_matrix = six;
  short_matrix[1] = {{"matrix", {{1, 0, 0}, {0, 1, 0}}}};
  ExpectError(WithOrientations(short_matrix), "waypoints[1].orientation.matrix",
              "expected 3 rows, got 2");
  std::vector<json> short_q = six;
  short_q[1] = {{"quaternion", {1, 0, 0}}};
  ExpectError(WithOrientations(short_q), "waypoints[1].orientation.quaternion",
              "expected 4 numbers");
  std::vector<json> short_euler = six;
  short_euler[1] = {{"euler_zxz", {1, 0}}};
  ExpectError(WithOrientations(short_euler), "waypoints[1].orientation.euler_zxz",
              "expected 3 numbers");
  std::vector<json> two_forms = six;
  two_forms[2] = {{"quaternion", {1, 0, 0, 0}}, {"euler_zxz", {0, 0, 0}}};
  ExpectError(WithOrientations(two_forms), "waypoints[2].orientation",
              "exactly one of");
  std::vector<json> unknown_form = six;
  unknown_form[2] = {{"rpy", {1, 0, 0}}};
  ExpectError(WithOrientations(unknown_form), "waypoints[2].orientation.rpy",
              "unknown field");

  // Partial orientations, and orientations together with rotations.
  std::vector<json> partial(six.begin(), six.begin() + 2);
  ExpectError(WithOrientations(partial), "waypoints[2].orientation", "missing");
  json both = ExampleJson();
  both["waypoints"][0]["orientation"] = identity;
  ExpectError(both, "waypoints[0].orientation", "together with \"rotations\"");

  // Two equal orientations on equal positions: a zero segment.
  std::vector<json> repeated = six;
  repeated[2] = six[1];
  json zero_segment = WithOrientations(repeated);
  zero_segment["waypoints"][2]["position"] = zero_segment["waypoints"][1]["position"];
  ExpectError(zero_segment, "waypoints[2].position", "zero length and zero angle");
}

TEST(PathIo, FileErrorsNameTheFile) {
  const std::string missing = TempFile("no-such-path-file.json");
  try {
    (void)ReadPathFile(missing);
    ADD_FAILURE();
  } catch (const PathError& e) {
    EXPECT_EQ(std::string(e.what()), missing + ": cannot open file");
  }
  const std::string bad = TempFile("bad-path-file.json");
  {
    json document = ExampleJson();
    document["rotations"][3]["axis"] = {0, 0};
    std::ofstream(bad) << document.dump(2);
  }
  try {
    (void)ReadPathFile(bad);
    ADD_FAILURE();
  } catch (const PathError& e) {
    EXPECT_TRUE(std::string(e.what()).starts_with(bad + ": rotations[3].axis: "))
        << e.what();
  }
}

// ---- round trips --------------------------------------------------------------

void ExpectSameSpec(const PathSpec& a, const PathSpec& b, double tolerance) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.angle_unit, b.angle_unit);
  EXPECT_EQ(a.limits.linear_velocity, b.limits.linear_velocity);
  EXPECT_EQ(a.limits.linear_acceleration, b.limits.linear_acceleration);
  EXPECT_NEAR(a.limits.angular_velocity, b.limits.angular_velocity, tolerance);
  EXPECT_NEAR(a.limits.angular_acceleration, b.limits.angular_acceleration,
              tolerance);
  EXPECT_EQ(a.blend_ratio, b.blend_ratio);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  for (std::size_t i = 0; i < a.positions.size(); ++i) {
    EXPECT_EQ(a.positions[i], b.positions[i]) << i;
  }
  ASSERT_EQ(a.angles.size(), b.angles.size());
  for (std::size_t i = 0; i < a.angles.size(); ++i) {
    EXPECT_NEAR(a.angles[i], b.angles[i], tolerance) << i;
    EXPECT_LT((a.axes[i] - b.axes[i]).norm(), tolerance) << i;
  }
  ASSERT_EQ(a.orientations.size(), b.orientations.size());
  for (std::size_t i = 0; i < a.orientations.size(); ++i) {
    EXPECT_LT(a.orientations[i].angularDistance(b.orientations[i]), tolerance)
        << i;
  }
  ASSERT_EQ(a.initial.has_value(), b.initial.has_value());
  if (a.initial) {
    EXPECT_EQ(a.initial->segment_times, b.initial->segment_times);
    EXPECT_EQ(a.initial->blend_half_times, b.initial->blend_half_times);
  }
}

TEST(PathIo, RoundTripsThroughJsonAndFiles) {
  const PathSpec example = ReadPathFile(ExamplePath());
  ExpectSameSpec(example, ParsePath(ToJson(example)), 1e-14);
  const std::string file = TempFile("round-trip.json");
  WritePathFile(example, file);
  ExpectSameSpec(example, ReadPathFile(file), 1e-14);

  // A generated path (no initial schedule; zero turns present).
  PathSpec random = GenerateRandomPath(200, 3);
  ExpectSameSpec(random, ParsePath(ToJson(random)), 1e-12);
  random.angle_unit = "rad";
  random.initial = Schedule{std::vector<double>(200, 2.5),
                            std::vector<double>(201, 0.25)};
  ExpectSameSpec(random, ParsePathText(ToJson(random).dump()), 1e-12);

  // Orientations that do not start at the identity are written per waypoint.
  json document = ExampleJson();
  document.erase("rotations");
  for (int i = 0; i <= 5; ++i) {
    document["waypoints"][i]["orientation"] = {
        {"euler_zxz", {20.0 + 7 * i, -30.0 + 11 * i, 5.0 * i * i}}};
  }
  const PathSpec turned = ParsePath(document);
  const json written = ToJson(turned);
  EXPECT_FALSE(written.contains("rotations"));
  EXPECT_TRUE(written["waypoints"][0]["orientation"].contains("quaternion"));
  ExpectSameSpec(turned, ParsePath(written), 1e-14);
}

// A generated path written by ToJson reads back to the same doubles, not
// only to rounding: the benchmark's in-process paths and the files
// `pathplan generate` writes must plan alike, and at 1e5 segments a
// difference in the last bit of one angle changes the solver's course.
TEST(PathIo, GeneratedPathsRoundTripBitForBit) {
  for (const std::uint64_t seed : {1u, 2u, 6u}) {
    const PathSpec a = GenerateRandomPath(3000, seed);
    const PathSpec b = ParsePathText(ToJson(a).dump());
    EXPECT_EQ(b.angle_unit, a.angle_unit) << seed;
    EXPECT_EQ(b.limits.linear_velocity, a.limits.linear_velocity) << seed;
    EXPECT_EQ(b.limits.linear_acceleration, a.limits.linear_acceleration) << seed;
    EXPECT_EQ(b.limits.angular_velocity, a.limits.angular_velocity) << seed;
    EXPECT_EQ(b.limits.angular_acceleration, a.limits.angular_acceleration) << seed;
    EXPECT_EQ(b.blend_ratio, a.blend_ratio) << seed;
    EXPECT_TRUE(b.positions == a.positions) << seed;
    ASSERT_EQ(b.axes.size(), a.axes.size()) << seed;
    ASSERT_EQ(b.angles.size(), a.angles.size()) << seed;
    ASSERT_EQ(b.orientations.size(), a.orientations.size()) << seed;
    int axes = 0, angles = 0, orientations = 0;
    for (std::size_t i = 0; i < a.axes.size(); ++i) {
      axes += a.axes[i] == b.axes[i] ? 0 : 1;
      angles += a.angles[i] == b.angles[i] ? 0 : 1;
    }
    for (std::size_t i = 0; i < a.orientations.size(); ++i)
      orientations += a.orientations[i].coeffs() == b.orientations[i].coeffs() ? 0 : 1;
    EXPECT_EQ(axes, 0) << seed;
    EXPECT_EQ(angles, 0) << seed;
    EXPECT_EQ(orientations, 0) << seed;
  }
  // Orientations not starting at the identity are written as quaternions
  // and read back bit for bit too (a unit quaternion is kept as written).
  {
    PathSpec turned = GenerateRandomPath(3000, 5);
    const Eigen::Quaterniond start(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.0, 0.6, 0.8)));
    for (Eigen::Quaterniond& q : turned.orientations) q = (start * q).normalized();
    const json written = ToJson(turned);
    ASSERT_FALSE(written.contains("rotations"));
    const PathSpec back = ParsePath(written);
    ASSERT_EQ(back.orientations.size(), turned.orientations.size());
    int different = 0;
    for (std::size_t i = 0; i < turned.orientations.size(); ++i)
      different += back.orientations[i].coeffs() == turned.orientations[i].coeffs() ? 0 : 1;
    EXPECT_EQ(different, 0);
  }
  // Through a file as `pathplan generate` writes it, in degrees: 15, not
  // 14.999999999999998, for K_alpha.
  const PathSpec a = GenerateRandomPath(500, 4);
  const std::string file = TempFile("generated.json");
  WritePathFile(a, file);
  const PathSpec b = ReadPathFile(file);
  EXPECT_EQ(b.angle_unit, "deg");
  EXPECT_EQ(b.angles, a.angles);
  EXPECT_TRUE(b.axes == a.axes);
  EXPECT_EQ(b.limits.angular_acceleration, a.limits.angular_acceleration);
  std::ifstream in(file);
  const json written = json::parse(in);
  EXPECT_EQ(written["limits"]["angular_acceleration"].get<double>(), 15.0);
  // An angle no number in degrees reads back to (no double d near
  // a / degree has d * degree == a): the spec is written in radians, and
  // still reads back exactly.
  const double degree = std::numbers::pi / 180.0;
  const auto has_degree_value = [&](double angle) {
    double d = angle / degree;
    for (int k = 0; k < 40; ++k) d = std::nextafter(d, 0.0);
    for (int k = 0; k < 80; ++k, d = std::nextafter(d, 1e9))
      if (d * degree == angle) return true;
    return false;
  };
  // (Between 0.5585 and 1 rad, 32-64 deg, the degree values are 1.1 ulps
  // of the angle apart, so about one angle in ten has none.)
  double lonely = 0.9;
  for (int k = 0; k < 1000 && has_degree_value(lonely); ++k) lonely = std::nextafter(lonely, 1.0);
  ASSERT_FALSE(has_degree_value(lonely));
  PathSpec odd = a;
  odd.angles[7] = lonely;
  odd.orientations = ComposeOrientations(odd.axes, odd.angles);
  const json odd_json = ToJson(odd);
  EXPECT_EQ(odd_json["angle_unit"], "rad");
  const PathSpec odd_back = ParsePath(odd_json);
  EXPECT_EQ(odd_back.angles, odd.angles);
  EXPECT_EQ(odd_back.limits.angular_velocity, odd.limits.angular_velocity);
}

TEST(PathIo, ValidateChecksProgrammaticSpecs) {
  PathSpec spec = ReadPathFile(ExamplePath());
  EXPECT_NO_THROW(ValidatePathSpec(spec));
  PathSpec bad = spec;
  bad.axes[1] *= 2.0;
  EXPECT_THROW(ValidatePathSpec(bad), PathError);
  bad = spec;
  bad.angles.pop_back();
  EXPECT_THROW(ValidatePathSpec(bad), PathError);
  bad = spec;
  bad.blend_ratio = 1.0;
  EXPECT_THROW(ValidatePathSpec(bad), PathError);
  bad = spec;
  bad.initial->blend_half_times[0] = 0.0;
  EXPECT_THROW(ValidatePathSpec(bad), PathError);
  bad = spec;
  bad.orientations.clear();  // allowed: the planner does not need them
  EXPECT_NO_THROW(ValidatePathSpec(bad));
}

}  // namespace
}  // namespace slp::path
