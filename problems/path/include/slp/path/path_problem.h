// slp/path/path_problem.h — Luh & Lin's minimum-time path schedule as an
// slp::Problem.
//
// Given a PathSpec (corners p^0..p^m, turns theta_i about rho^i, limits,
// blend ratio K), find the segment times T_1..T_m and blend half-times
// tau_0..tau_m that minimise the traversal time
//
//     ET = tau_0 + sum_i T_i + tau_m                                  (21)
//
// under the velocity, acceleration and blend-ratio limits of the paper
// (equation numbers are Luh & Lin 1981, see MODEL.md).
//
//     slp::path::PathProblem problem(slp::path::ReadPathFile("path.json"));
//     slp::SolveResult result = slp::Solve(problem, options);
//     slp::path::Schedule schedule = problem.ToSchedule(result.x);
//
// Variables (n = 2m+1): T_i (i = 1..m) at index i-1, tau_j (j = 0..m) at
// index m+j.
//
// Column bounds (exact): T_i >= max(D_i/K_v, theta_i/K_omega) — rows (25)
// and (35), which are single-variable and so are bounds — and tau_j >= 0.
// Upper bounds are +infinity.
//
// Rows (every row is g(x) <= 0; 4m+2 rows in this order):
//   [0, m)        (19)[i]  tau_i - T_i/K <= 0,          i = 1..m    linear
//   [m, 2m)       (20)[j]  tau_j - T_{j+1}/K <= 0,      j = 0..m-1  linear
//                 (in the scaled and ratio forms both are multiplied by
//                 K / T_min of their segment, T_min = the column bound below,
//                 so that 1e-9 on them is at most 1e-9 relative to T/K)
//   [2m, 4m+2)    per blend j = 0..m, two rows: linear acceleration at
//                 row 2m+2j, angular acceleration at row 2m+2j+1:
//                   j = 0:        (31), (39)
//                   0 < j < m:    (30)[i=j], (38)[i=j]
//                   j = m:        (32), (40)
// With m = 1 there are no (30)/(38) rows; (31), (32), (39), (40) all
// involve T_1. No row is dropped even when it is trivially satisfied (a
// zero turn makes (39) read -2 K_alpha tau_0 T_1 <= 0).
//
// Row forms of the nonlinear rows (same feasible set for T > 0, tau >= 0):
//   RowForm::kPaper (default): the paper's polynomial forms, which the
//   paper linearises by first-order Taylor expansion, so MAP/DAPA iterates
//   reproduce its tables only with these:
//     (30) T_i^2 D_{i+1}^2 + T_{i+1}^2 D_i^2 - 2 T_i T_{i+1} C_{i+1}
//            - 4 K_a^2 tau_i^2 T_i^2 T_{i+1}^2                         [cm^2 s^2]
//     (31) D_1 - 2 K_a tau_0 T_1,  (32) D_m - 2 K_a tau_m T_m          [cm]
//     (38), (39), (40): the same with theta, R, K_alpha.
//   RowForm::kScaled: each row divided by its positive time factor so that
//   it is measured in seconds (or s^2) and its size no longer grows like
//   T^4; this suits a trust-region method, whose merit function adds rows:
//     (30) (|v^{i+1} - v^i| / (2 K_a))^2 - tau_i^2
//          = (D_{i+1}^2/T_{i+1}^2 + D_i^2/T_i^2 - 2 C_{i+1}/(T_i T_{i+1}))
//            / (4 K_a^2) - tau_i^2                                     [s^2]
//          (= paper (30) / (4 K_a^2 T_i^2 T_{i+1}^2); squared, not the
//          norm itself, so that it stays smooth where v^{i+1} = v^i)
//     (31) D_1 / (2 K_a T_1) - tau_0,  (32) D_m / (2 K_a T_m) - tau_m  [s]
//     (38)-(40): the same with theta, R, K_alpha.
//   The scaled rows are undefined at T_i <= 0; evaluations there return
//   EvalStatus::kFailed (the column bounds keep T_i > 0).
//   RowForm::kRatio: the scaled rows divided by tau_j (end blends) or
//   tau_j^2 (middle blends), so each row is dimensionless:
//     (31) D_1 / (2 K_a tau_0 T_1) - 1        = a / K_a - 1
//     (30) (|v^{i+1} - v^i| / (2 K_a tau_i))^2 - 1 = (a / K_a)^2 - 1
//   An absolute feasibility tolerance on these rows is a relative tolerance
//   on the limits (1e-9 on the row is a ratio a/K_a <= 1 + 1e-9, resp.
//   1 + 5e-10), which the seconds-valued scaled rows do not give when tau
//   is small. Undefined at tau_j <= 0 (kFailed). Default of the trust
//   region in `pathplan`.
//
// Here D_i = |p^i - p^{i-1}|, C_{i+1} = (p^{i+1}-p^i).(p^i-p^{i-1}),
// R_{i+1} = (rho^{i+1}.rho^i) theta_{i+1} theta_i, all precomputed; every
// evaluation is O(m) and allocation-free.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "slp/path/path_spec.h"
#include "slp/problem.h"

namespace slp::path {

/// A 3-vector in long double (see PathProblem's step_exact_).
using ExactVector = std::array<long double, 3>;

/// How the nonlinear rows are written; see the header comment.
enum class RowForm { kPaper, kScaled, kRatio };

class PathProblem : public slp::Problem {
 public:
  /// Validates `spec` (throws PathError) and precomputes the path data.
  explicit PathProblem(PathSpec spec, RowForm form = RowForm::kPaper);

  // ---- slp::Problem -------------------------------------------------------
  [[nodiscard]] int num_variables() const override { return 2 * m_ + 1; }
  [[nodiscard]] int num_constraints() const override { return 4 * m_ + 2; }
  void variable_bounds(std::span<double> lower,
                       std::span<double> upper) const override;
  void constraint_bounds(std::span<double> lower,
                         std::span<double> upper) const override;
  /// The file's "initial" schedule if it had one, else FeasibleStart().
  [[nodiscard]] bool start_point(std::span<double> x) const override;
  [[nodiscard]] bool constraint_is_linear(int row) const override {
    return row < 2 * m_;
  }
  /// The ratio rows divide by tau_j, so tau_j = 0 cannot be evaluated.
  [[nodiscard]] bool lower_bound_is_open(int j) const override {
    return form_ == RowForm::kRatio && j >= m_;
  }
  [[nodiscard]] bool objective_is_linear() const override { return true; }
  [[nodiscard]] EvalStatus objective(std::span<const double> x,
                                     double& f) const override;
  [[nodiscard]] EvalStatus objective_gradient(
      std::span<const double> x, std::span<double> gradient) const override;
  [[nodiscard]] EvalStatus constraints(std::span<const double> x,
                                       std::span<double> g) const override;
  [[nodiscard]] SparsityPattern jacobian_structure() const override;
  [[nodiscard]] EvalStatus jacobian_values(
      std::span<const double> x, std::span<double> values) const override;
  /// Rows (19)/(20) and the blends' rows of `rows` only (a blend's two rows
  /// together), the same values as constraints() / jacobian_values().
  [[nodiscard]] EvalStatus constraints_of_rows(std::span<const double> x,
                                               std::span<const int> rows,
                                               std::span<double> g) const override;
  [[nodiscard]] EvalStatus jacobian_values_of_rows(std::span<const double> x,
                                                   std::span<const int> rows,
                                                   std::span<double> values) const override;
  /// Step 5' (lines of indifference): tau_0 = T_1/K, tau_m = T_m/K,
  /// tau_j = min(T_j, T_{j+1})/K. Returns true if any tau changed. From a
  /// feasible point this only lengthens blends, so the point stays feasible.
  bool reset(std::span<double> x) const override;
  /// JumpToFastBranches(x, 1) unless set_branch_jumps(false): true if some
  /// segment moved to a faster branch (the engine then checks the point and
  /// solves again from it).
  bool leave_local_minimum(std::span<double> x) const override;
  [[nodiscard]] std::string name() const override;
  /// "T1".."Tm", "tau0".."taum".
  [[nodiscard]] std::string variable_name(int j) const override;
  /// "(19)[i=1]", "(20)[j=0]", "(30)[i=2]", "(38)[i=2]", "(31)", "(40)", ...
  [[nodiscard]] std::string constraint_name(int i) const override;

  // ---- layout -------------------------------------------------------------
  [[nodiscard]] int num_segments() const { return m_; }
  [[nodiscard]] RowForm row_form() const { return form_; }
  /// Slow-branch jumps (JumpToFastBranches) at the end of FeasibleStart and
  /// in leave_local_minimum; on by default. Off gives the start and the
  /// solves of the fifteenth session's code.
  void set_branch_jumps(bool on) { branch_jumps_ = on; }
  [[nodiscard]] bool branch_jumps() const { return branch_jumps_; }
  /// Column of T_i, i = 1..m.
  [[nodiscard]] int segment_time_index(int i) const { return i - 1; }
  /// Column of tau_j, j = 0..m.
  [[nodiscard]] int blend_half_time_index(int j) const { return m_ + j; }
  /// Row of the linear / angular acceleration limit at blend j = 0..m.
  [[nodiscard]] int linear_acceleration_row(int j) const {
    return 2 * m_ + 2 * j;
  }
  [[nodiscard]] int angular_acceleration_row(int j) const {
    return 2 * m_ + 2 * j + 1;
  }

  // ---- schedules and checks -----------------------------------------------
  [[nodiscard]] const PathSpec& spec() const { return spec_; }
  /// D_i (i = 1..m at index i-1).
  [[nodiscard]] const std::vector<double>& segment_lengths() const {
    return length_;
  }
  /// theta_i in radians (index i-1).
  [[nodiscard]] const std::vector<double>& segment_angles() const {
    return angle_;
  }
  /// max(D_i/K_v, theta_i/K_omega) (index i-1).
  [[nodiscard]] const std::vector<double>& segment_time_lower_bounds() const {
    return time_lower_;
  }

  /// Splits x (length 2m+1) into T and tau. Throws std::invalid_argument on
  /// a wrong length.
  [[nodiscard]] Schedule ToSchedule(std::span<const double> x) const;
  /// The inverse of ToSchedule.
  [[nodiscard]] std::vector<double> FromSchedule(const Schedule& s) const;

  /// A strictly feasible schedule: T_i at its lower bound (floored at
  /// 1e-9 s) and tau_j = min(T_j, T_{j+1})/K; then, corner by corner, a
  /// blend over 99 % of its acceleration limits raises the shorter of its
  /// two times to a common time that brings it to 99 % (sweeps until no
  /// blend is over); if some blend still is, T and tau scaled together by
  /// the least power of 1.25 that leaves every blend at or below 99 %
  /// (accelerations fall like 1/s^2); last JumpToFastBranches(x, 0.99)
  /// (unless set_branch_jumps(false)), since raising a short segment to
  /// its neighbour's time can leave it on its slow branch. Rows (19), (20)
  /// and some velocity bounds may hold with equality; they are linear.
  [[nodiscard]] Schedule FeasibleStart() const;

  /// The feasible set is not connected in T_i alone. Slowing a short
  /// segment between two faster ones first raises the velocity change of
  /// its blends faster than it lengthens them (tau_j <= T_i/K), then the
  /// other way round: with its neighbours fixed, T_i can be feasible near
  /// the neighbours' speed (the fast branch) and again only well above it
  /// (the slow branch), with infeasible times between. Every local method
  /// stays on the branch it starts on, and a short run of such segments
  /// can sit on its slow branch as one. For each segment i in turn (its
  /// neighbours as they are then) and windows i, i..i+1, i..i+2: if
  /// scaling the window's times by one factor s < 1, with the tau of the
  /// blends at and inside the window at their caps (19)/(20), is feasible
  /// for some s and an infeasible s lies between that one and 1, the
  /// window moves to the lowest s of that lower branch (found by
  /// bisection) and those tau to their caps; blends at most max_ratio of
  /// their acceleration limits count as feasible. The first window that
  /// moves ends segment i's turn. Returns the number of windows moved;
  /// all other values are left exactly as they were. Tries about 36
  /// factors per window (a geometric grid and the speed-matching ones).
  int JumpToFastBranches(std::span<double> x, double max_ratio) const;

  /// A local minimum of a connected part of the feasible set can still be
  /// beaten by moving a short segment and both its neighbours at once (one
  /// down, the others up): no common factor of JumpToFastBranches does
  /// that. For each segment i shorter than both neighbours (in turn, x as
  /// it is then), with T_{i-2} and T_{i+2} fixed and every tau of blends
  /// i-1..i+2 at its cap: T_i on a grid of about 16 values (down to its
  /// lower bound, up to 1.5 T_i); for each, each neighbour goes to its
  /// lowest feasible time (the two sides share no blend once T_i is
  /// fixed, so this is the window's exact minimum for that T_i up to a
  /// 8-point grid and bisection). The lowest total moves x if it is below
  /// the current one by more than 1e-9 of it. Blends at most max_ratio of
  /// their limits count as feasible. Returns the number of windows moved.
  int SearchNeighbourhoods(std::span<double> x, double max_ratio) const;

  /// The largest violation of any bound or row, each relative to its
  /// natural scale, form-independent: T_i >= L_i as (L_i - T_i)/L_i;
  /// tau_j >= 0 relative to the neighbouring T/K; (19), (20) relative to
  /// T/K; an acceleration row as (a - K_a)/K_a with a = |v^{j+1} - v^j| /
  /// (2 tau_j) the blend's acceleration (angular likewise). 0 when x is
  /// feasible; +inf for non-finite x, T_i <= 0, or a velocity change with
  /// tau_j <= 0. If `where` is given it receives the name of the worst
  /// bound or row.
  [[nodiscard]] double MaxRelativeViolation(std::span<const double> x,
                                            std::string* where = nullptr) const;

 private:
  // Row r of (19) (r < m: tau_{r+1} under segment r's cap) or (20) (m <= r
  // < 2m: tau_{r-m} under segment r-m's cap), and its two Jacobian values
  // (T_i, then the tau), at positions 2r and 2r + 1.
  [[nodiscard]] int CapSegment(int r) const { return r < m_ ? r : r - m_; }
  [[nodiscard]] double CapRowValue(const double* t, const double* tau, int r) const {
    const int i = CapSegment(r);
    return ((r < m_ ? tau[i + 1] : tau[i]) - t[i] / k_) * cap_weight_[i];
  }
  void CapRowJacobian(int r, double* v) const {
    const double w = cap_weight_[static_cast<std::size_t>(CapSegment(r))];
    v[0] = (-1.0 / k_) * w;
    v[1] = w;
  }
  // Blend j's two acceleration rows (linear, angular) in this form; false
  // where they cannot be evaluated (scaled forms: a neighbouring T <= 0;
  // ratio form: also tau_j <= 0). Finiteness is the caller's check.
  bool BlendRowValues(const double* t, const double* tau, int j, double rows[2]) const;
  // Their Jacobian values, the linear row's entries first, each row's in
  // pattern order (T_j, T_{j+1}, tau_j as present): BlendEntries(j) each.
  bool BlendRowJacobian(const double* t, const double* tau, int j, double* values) const;
  // Entries of each of blend j's rows (2 at the end blends, else 3) and the
  // position of the blend's first entry in the Jacobian.
  [[nodiscard]] int BlendEntries(int j) const { return (j > 0 ? 1 : 0) + (j < m_ ? 1 : 0) + 1; }
  [[nodiscard]] std::size_t BlendJacobianOffset(int j) const {
    return 4 * static_cast<std::size_t>(m_) + (j == 0 ? 0 : 4 + 6 * static_cast<std::size_t>(j - 1));
  }
  // JumpToFastBranches: windows of up to this many consecutive segments
  // move together (a short run on its slow branch moves as one).
  static constexpr int kMaxJumpWidth = 3;
  struct WindowScratch {  // reused buffers, no allocation per window
    std::vector<double> times, taus, candidates;
  };
  // Moves T of segments first..first+width-1 by one factor to the lowest
  // point of a disconnected lower branch, if there is one (true).
  bool JumpWindow(std::span<double> x, int first, int width, double max_ratio,
                  WindowScratch& scratch) const;
  // Throws std::invalid_argument naming `who` unless size is 2m+1.
  void RequireFullSize(std::size_t size, const char* who) const;
  // SearchNeighbourhoods for segment i (true if x moved).
  bool SearchNeighbourhood(std::span<double> x, int i, double max_ratio) const;
  // The largest tau_j that (19)/(20) allow at x: T/K of the shorter
  // neighbour, the rows' own expression (reset() writes it).
  double TauCap(std::span<const double> x, int j) const;
  // Both accelerations of blend j at most max_ratio of their limits.
  bool BlendWithin(std::span<const double> x, int j, double max_ratio) const;
  // Accelerations of blend j (0..m) at schedule x, with velocities from the
  // stored segment vectors (accurate when v^{j+1} ~ v^j).
  void BlendAccelerations(std::span<const double> x, int j, double& linear,
                          double& angular) const;

  PathSpec spec_;
  RowForm form_;
  bool branch_jumps_ = true;
  int m_ = 0;
  double k_ = 4.0;                      // Blend ratio K.
  double ka_ = 0.0, kalpha_ = 0.0;      // Acceleration limits.
  std::vector<double> length_;          // D_i, index i-1.
  std::vector<double> length_sq_;       // D_i^2.
  std::vector<double> angle_;           // theta_i, index i-1.
  std::vector<double> angle_sq_;        // theta_i^2.
  std::vector<double> dot_c_;           // C_{j+1} at blend j (1..m-1), index j.
  std::vector<double> dot_r_;           // R_{j+1} at blend j, index j.
  std::vector<double> time_lower_;      // Lower bound of T_i, index i-1.
  std::vector<double> cap_weight_;      // Row (19)/(20) weight of segment i.
  std::vector<Eigen::Vector3d> step_;   // p^i - p^{i-1}, index i-1.
  std::vector<Eigen::Vector3d> turn_;   // theta_i rho^i, index i-1.
  // The same in long double: the difference of two doubles is then (all but)
  // exact. At a nearly collinear corner the velocity change is a small
  // difference of large velocities, and the double-rounded steps put the
  // rows 2e-8 relative off the exact path (found by the validator once tau
  // reached 7e-12 s there).
  std::vector<ExactVector> step_exact_;
  std::vector<ExactVector> turn_exact_;
};

}  // namespace slp::path
