// slp/path/path_io.h — reading and writing Luh & Lin path files (JSON).
//
// A path file states the corners of a Cartesian hand path, the turn of the
// hand over each segment, the hand's limits and optionally a start schedule:
//
//   {
//     "name": "Luh & Lin 1981 example",            // optional
//     "angle_unit": "deg",                         // "deg" | "rad"; applies
//                                                  // to every angle, K_omega,
//                                                  // K_alpha and euler_zxz
//     "limits": {"linear_velocity": 40, "linear_acceleration": 20,
//                "angular_velocity": 45, "angular_acceleration": 15},
//     "blend_ratio": 4,                            // K >= 2
//     "waypoints": [{"position": [0, -40, 30]}, ...],          // m+1 >= 2
//     "rotations": [{"axis": [1, 0, 0], "angle": 90}, ...],    // m
//     "initial": {"segment_times": 8, "blend_half_times": 1}   // optional
//   }
//
// Orientation is given EITHER as "rotations" (axis fixed in hand
// coordinates; axes are normalised (one already of unit length, to within
// 4 ulps, is kept as written), a negative angle flips the axis, the
// orientations are composed from Omega^0 = I) OR as an "orientation" on
// every waypoint: {"matrix": [[..],[..],[..]]} (rows; the columns are n, s,
// a), {"quaternion": [w, x, y, z]} (normalised, unless of unit length to
// 4 ulps) or {"euler_zxz": [alpha, beta, gamma]}.
// A file with neither describes a pure translation (every angle zero).
// "initial" entries are each a number (used for every segment / blend) or
// an array of length m (segment_times) or m+1 (blend_half_times).
//
// Fields are checked strictly: unknown keys (except "comment" and keys
// beginning with "_"), duplicate keys, wrong types and lengths, non-finite
// or overflowing numbers, non-positive limits or times, K < 2, and a segment
// with zero length and zero turn are all errors. Every error is a PathError
// whose what() is one line that starts with the offending field, e.g.
// "waypoints[3].orientation.quaternion: zero quaternion".
//
// ToJson/WritePathFile write a file that ParsePath reads back to the same
// PathSpec bit for bit, so a generated path plans exactly as the file
// written from it: "rotations" when Omega^0 is the identity (angles in the
// spec's unit when every one has a number in degrees that reads back to it
// exactly, else in radians), otherwise a quaternion per waypoint (a unit
// quaternion, like a unit axis, is kept as written).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "slp/path/path_spec.h"

namespace slp::path {

/// Builds a PathSpec (internal units: radians) from a parsed JSON document.
[[nodiscard]] PathSpec ParsePath(const nlohmann::json& document);

/// Parses JSON text, reporting syntax errors and number overflow with the
/// field they occur in. A non-empty `source` (a file name) prefixes every
/// message as "source: ".
[[nodiscard]] PathSpec ParsePathText(std::string_view text,
                                     std::string_view source = "");

/// Reads and parses a path file.
[[nodiscard]] PathSpec ReadPathFile(const std::string& filename);

/// The JSON form of a spec, in spec.angle_unit ("deg" or "rad").
[[nodiscard]] nlohmann::json ToJson(const PathSpec& spec);

/// Writes ToJson(spec), indented, to `filename`. Throws PathError on I/O
/// failure.
void WritePathFile(const PathSpec& spec, const std::string& filename);

/// Checks the invariants the planner relies on (sizes, finite values, unit
/// axes, positive limits, K >= 2, no segment with zero length and zero
/// angle, a positive initial schedule of the right sizes). Throws PathError
/// naming the PathSpec member at fault. ParsePath calls it on its result.
void ValidatePathSpec(const PathSpec& spec);

}  // namespace slp::path
