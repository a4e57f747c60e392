#include "slp/path/path_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "slp/path/path_io.h"

namespace slp::path {
namespace {

// Blend-acceleration rows share two shapes: a middle blend between segments
// with times a = T_j, b = T_{j+1}, and an end blend (from or to rest) next to
// one segment with time t. `limit` is K_a or K_alpha; for the middle rows
// p = D_{j+1}^2 (the coefficient of a^2), q = D_j^2, c = C_{j+1} (or the
// angular theta^2 and R).

struct RowGradient3 {
  double da, db, dtau;
};
struct RowGradient2 {
  double dt, dtau;
};

// Paper (30)/(38): a^2 p + b^2 q - 2 a b c - 4 L^2 tau^2 a^2 b^2.
inline double PaperMiddle(double a, double b, double tau, double p, double q,
                          double c, double four_l2) {
  return a * a * p + b * b * q - 2.0 * a * b * c -
         four_l2 * tau * tau * a * a * b * b;
}
inline RowGradient3 PaperMiddleGradient(double a, double b, double tau,
                                        double p, double q, double c,
                                        double four_l2) {
  const double tau2 = tau * tau;
  return {2.0 * a * p - 2.0 * b * c - 2.0 * four_l2 * tau2 * a * b * b,
          2.0 * b * q - 2.0 * a * c - 2.0 * four_l2 * tau2 * a * a * b,
          -2.0 * four_l2 * tau * a * a * b * b};
}

// Scaled (30)/(38) from the segment vectors u = d_{j+1} (time b) and
// w = d_j (time a): |u/b - w/a|^2 / (4 L^2) - tau^2, i.e. the paper's
// (p/b^2 + q/a^2 - 2c/(ab)) / (4 L^2) - tau^2, but with the velocity change
// formed as a vector difference, so it keeps its digits at a nearly
// collinear corner where the expanded form cancels (and can go negative).
// In long double: at a corner where |v^{i+1} - v^i| is 1e-7 of |v| the
// difference loses 7 digits, and in double the row was off by ~5e-9
// relative to the limit (the validator's long-double recomputation found
// schedules 6.8e-9 over K_a that these rows called feasible).
inline double VectorMiddle(double a, double b, double tau, const ExactVector& u,
                           const ExactVector& w, double inv_four_l2) {
  long double sq = 0.0L;
  for (int k = 0; k < 3; ++k) {
    const long double d = u[k] / b - w[k] / a;
    sq += d * d;
  }
  return static_cast<double>(sq * inv_four_l2 - static_cast<long double>(tau) * tau);
}
inline RowGradient3 VectorMiddleGradient(double a, double b, double tau,
                                         const Eigen::Vector3d& u,
                                         const Eigen::Vector3d& w, double inv_four_l2) {
  const Eigen::Vector3d dv = u / b - w / a;
  return {2.0 * dv.dot(w) / (a * a) * inv_four_l2, -2.0 * dv.dot(u) / (b * b) * inv_four_l2,
          -2.0 * tau};
}

// Paper (31)/(32)/(39)/(40): d - 2 L tau t.
inline double PaperEnd(double t, double tau, double d, double limit) {
  return d - 2.0 * limit * tau * t;
}
inline RowGradient2 PaperEndGradient(double t, double tau, double limit) {
  return {-2.0 * limit * tau, -2.0 * limit * t};
}

// Scaled (31)/(32)/(39)/(40): d / (2 L t) - tau.
inline double ScaledEnd(double t, double tau, double d, double limit) {
  return d / (2.0 * limit * t) - tau;
}
inline RowGradient2 ScaledEndGradient(double t, double d, double limit) {
  return {-d / (2.0 * limit * t * t), -1.0};
}

bool AllFinite(std::span<const double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

PathProblem::PathProblem(PathSpec spec, RowForm form)
    : spec_(std::move(spec)), form_(form) {
  ValidatePathSpec(spec_);
  m_ = spec_.num_segments();
  k_ = spec_.blend_ratio;
  ka_ = spec_.limits.linear_acceleration;
  kalpha_ = spec_.limits.angular_acceleration;

  const std::size_t m = static_cast<std::size_t>(m_);
  length_.resize(m);
  length_sq_.resize(m);
  angle_.resize(m);
  angle_sq_.resize(m);
  time_lower_.resize(m);
  step_.resize(m);
  turn_.resize(m);
  step_exact_.resize(m);
  turn_exact_.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    step_[i] = spec_.positions[i + 1] - spec_.positions[i];
    turn_[i] = spec_.angles[i] * spec_.axes[i];
    for (int k = 0; k < 3; ++k) {
      step_exact_[i][k] = static_cast<long double>(spec_.positions[i + 1][k]) - spec_.positions[i][k];
      turn_exact_[i][k] = static_cast<long double>(spec_.angles[i]) * spec_.axes[i][k];
    }
    length_sq_[i] = step_[i].squaredNorm();
    length_[i] = std::sqrt(length_sq_[i]);
    angle_[i] = spec_.angles[i];
    angle_sq_[i] = angle_[i] * angle_[i];
    // (25) and (35) are single-variable rows: exact column bounds.
    time_lower_[i] = std::max(length_[i] / spec_.limits.linear_velocity,
                              angle_[i] / spec_.limits.angular_velocity);
  }
  // Rows (19)/(20) in the scaled and ratio forms are divided by T_min/K, the
  // least value T_i/K can take: the engine's absolute tolerance (1e-9) on
  // them is then at most 1e-9 relative to the cap T_i/K, however short the
  // segment (in seconds, a 1e-6 s segment had 1e-3 relative slack). The
  // paper form keeps the paper's rows in seconds.
  cap_weight_.assign(m, 1.0);
  if (form_ != RowForm::kPaper) {
    for (std::size_t i = 0; i < m; ++i) {
      const double w = k_ / time_lower_[i];
      if (std::isfinite(w) && w > 0.0) cap_weight_[i] = w;
    }
  }
  dot_c_.assign(m + 1, 0.0);
  dot_r_.assign(m + 1, 0.0);
  for (std::size_t j = 1; j < m; ++j) {
    dot_c_[j] = step_[j].dot(step_[j - 1]);
    dot_r_[j] = spec_.axes[j].dot(spec_.axes[j - 1]) * angle_[j] *
                angle_[j - 1];
  }
}

void PathProblem::variable_bounds(std::span<double> lower,
                                  std::span<double> upper) const {
  for (int i = 0; i < m_; ++i) {
    lower[i] = time_lower_[i];
    upper[i] = kInfinity;
  }
  for (int j = 0; j <= m_; ++j) {
    lower[m_ + j] = 0.0;
    upper[m_ + j] = kInfinity;
  }
}

void PathProblem::constraint_bounds(std::span<double> lower,
                                    std::span<double> upper) const {
  std::fill(lower.begin(), lower.end(), -kInfinity);
  std::fill(upper.begin(), upper.end(), 0.0);
}

bool PathProblem::start_point(std::span<double> x) const {
  const std::vector<double> start =
      FromSchedule(spec_.initial ? *spec_.initial : FeasibleStart());
  std::copy(start.begin(), start.end(), x.begin());
  return true;
}

EvalStatus PathProblem::objective(std::span<const double> x, double& f) const {
  double sum = x[m_] + x[2 * m_];
  for (int i = 0; i < m_; ++i) sum += x[i];
  f = sum;
  return std::isfinite(sum) ? EvalStatus::kOk : EvalStatus::kFailed;
}

EvalStatus PathProblem::objective_gradient(std::span<const double> /*x*/,
                                           std::span<double> gradient) const {
  std::fill(gradient.begin(), gradient.end(), 0.0);
  for (int i = 0; i < m_; ++i) gradient[i] = 1.0;
  gradient[m_] = 1.0;
  gradient[2 * m_] = 1.0;  // Distinct from tau_0 since m >= 1.
  return EvalStatus::kOk;
}

// Blend j's rows: the paper's polynomial forms, or the scaled forms (each
// row divided by its positive time factor); the ratio form divides those by
// tau_j (end blends, rows in s) or tau_j^2 (middle blends, rows in s^2), so
// the row becomes (acceleration / limit) - 1, resp. its square minus 1.
bool PathProblem::BlendRowValues(const double* t, const double* tau, int j,
                                 double rows[2]) const {
  const bool end = j == 0 || j == m_;
  const int seg = j == 0 ? 0 : m_ - 1;  // an end blend's segment
  if (form_ == RowForm::kPaper) {
    if (end) {
      rows[0] = PaperEnd(t[seg], tau[j], length_[seg], ka_);      // (31), (32)
      rows[1] = PaperEnd(t[seg], tau[j], angle_[seg], kalpha_);   // (39), (40)
    } else {
      const double a = t[j - 1], b = t[j];
      rows[0] = PaperMiddle(a, b, tau[j], length_sq_[j], length_sq_[j - 1], dot_c_[j],
                            4.0 * ka_ * ka_);                       // (30)
      rows[1] = PaperMiddle(a, b, tau[j], angle_sq_[j], angle_sq_[j - 1], dot_r_[j],
                            4.0 * kalpha_ * kalpha_);               // (38)
    }
    return true;
  }
  if (end) {
    if (!(t[seg] > 0.0)) return false;
    rows[0] = ScaledEnd(t[seg], tau[j], length_[seg], ka_);
    rows[1] = ScaledEnd(t[seg], tau[j], angle_[seg], kalpha_);
  } else {
    const double a = t[j - 1], b = t[j];
    if (!(a > 0.0) || !(b > 0.0)) return false;
    rows[0] = VectorMiddle(a, b, tau[j], step_exact_[j], step_exact_[j - 1],
                           1.0 / (4.0 * ka_ * ka_));
    rows[1] = VectorMiddle(a, b, tau[j], turn_exact_[j], turn_exact_[j - 1],
                           1.0 / (4.0 * kalpha_ * kalpha_));
  }
  if (form_ == RowForm::kRatio) {
    if (!(tau[j] > 0.0)) return false;
    const double scale = end ? tau[j] : tau[j] * tau[j];
    rows[0] /= scale;
    rows[1] /= scale;
  }
  return true;
}

EvalStatus PathProblem::constraints(std::span<const double> x,
                                    std::span<double> g) const {
  const double* t = x.data();
  const double* tau = x.data() + m_;
  for (int r = 0; r < 2 * m_; ++r) g[r] = CapRowValue(t, tau, r);  // (19), (20)
  for (int j = 0; j <= m_; ++j) {
    double rows[2];
    if (!BlendRowValues(t, tau, j, rows)) return EvalStatus::kFailed;
    g[linear_acceleration_row(j)] = rows[0];
    g[angular_acceleration_row(j)] = rows[1];
  }
  return AllFinite(g.first(static_cast<std::size_t>(num_constraints()))) ? EvalStatus::kOk
                                                                         : EvalStatus::kFailed;
}

EvalStatus PathProblem::constraints_of_rows(std::span<const double> x,
                                            std::span<const int> rows,
                                            std::span<double> g) const {
  const double* t = x.data();
  const double* tau = x.data() + m_;
  int done = -1;  // the last blend written (its two rows are adjacent)
  for (int r : rows) {
    if (r < 0 || r >= num_constraints()) return EvalStatus::kFailed;
    if (r < 2 * m_) {  // (19) for segment r + 1, (20) for segment r - m + 1
      if (form_ != RowForm::kPaper && !(t[CapSegment(r)] > 0.0)) return EvalStatus::kFailed;
      g[r] = CapRowValue(t, tau, r);
      if (!std::isfinite(g[r])) return EvalStatus::kFailed;
      continue;
    }
    const int j = (r - 2 * m_) / 2;
    if (j == done) continue;
    double both[2];
    if (!BlendRowValues(t, tau, j, both) || !std::isfinite(both[0]) || !std::isfinite(both[1]))
      return EvalStatus::kFailed;
    g[linear_acceleration_row(j)] = both[0];
    g[angular_acceleration_row(j)] = both[1];
    done = j;
  }
  return EvalStatus::kOk;
}

SparsityPattern PathProblem::jacobian_structure() const {
  SparsityPattern pattern;
  const std::size_t entries = 10 * static_cast<std::size_t>(m_) + 2;
  pattern.rows.reserve(entries);
  pattern.cols.reserve(entries);
  const auto add = [&pattern](int row, int col) {
    pattern.rows.push_back(row);
    pattern.cols.push_back(col);
  };
  for (int i = 1; i <= m_; ++i) {  // (19): T_i, tau_i
    add(i - 1, segment_time_index(i));
    add(i - 1, blend_half_time_index(i));
  }
  for (int j = 0; j < m_; ++j) {  // (20): T_{j+1}, tau_j
    add(m_ + j, segment_time_index(j + 1));
    add(m_ + j, blend_half_time_index(j));
  }
  for (int j = 0; j <= m_; ++j) {
    for (int row : {linear_acceleration_row(j), angular_acceleration_row(j)}) {
      if (j > 0) add(row, segment_time_index(j));        // T_j
      if (j < m_) add(row, segment_time_index(j + 1));   // T_{j+1}
      add(row, blend_half_time_index(j));                // tau_j
    }
  }
  return pattern;
}

// Blend j's Jacobian values: the forms' gradients, and for the ratio form
// r = s / tau^p: dr/dT = (ds/dT) / tau^p, dr/dtau = (ds/dtau) / tau^p -
// p s / tau^{p+1}, with s the scaled row's value.
bool PathProblem::BlendRowJacobian(const double* t, const double* tau, int j,
                                   double* v) const {
  const bool end = j == 0 || j == m_;
  const int seg = j == 0 ? 0 : m_ - 1;
  if (form_ == RowForm::kPaper) {
    if (end) {
      for (double limit : {ka_, kalpha_}) {
        const RowGradient2 d = PaperEndGradient(t[seg], tau[j], limit);
        *v++ = d.dt;
        *v++ = d.dtau;
      }
    } else {
      const double a = t[j - 1], b = t[j];
      const RowGradient3 lin = PaperMiddleGradient(a, b, tau[j], length_sq_[j], length_sq_[j - 1],
                                                   dot_c_[j], 4.0 * ka_ * ka_);
      const RowGradient3 ang = PaperMiddleGradient(a, b, tau[j], angle_sq_[j], angle_sq_[j - 1],
                                                   dot_r_[j], 4.0 * kalpha_ * kalpha_);
      for (const RowGradient3& d : {lin, ang}) {
        *v++ = d.da;
        *v++ = d.db;
        *v++ = d.dtau;
      }
    }
    return true;
  }
  const double inv_four_ka2 = 1.0 / (4.0 * ka_ * ka_);
  const double inv_four_kalpha2 = 1.0 / (4.0 * kalpha_ * kalpha_);
  double* const first = v;
  if (end) {
    if (!(t[seg] > 0.0)) return false;
    for (const RowGradient2& d :
         {ScaledEndGradient(t[seg], length_[seg], ka_), ScaledEndGradient(t[seg], angle_[seg], kalpha_)}) {
      *v++ = d.dt;
      *v++ = d.dtau;
    }
  } else {
    const double a = t[j - 1], b = t[j];
    if (!(a > 0.0) || !(b > 0.0)) return false;
    const RowGradient3 lin = VectorMiddleGradient(a, b, tau[j], step_[j], step_[j - 1], inv_four_ka2);
    const RowGradient3 ang = VectorMiddleGradient(a, b, tau[j], turn_[j], turn_[j - 1], inv_four_kalpha2);
    for (const RowGradient3& d : {lin, ang}) {
      *v++ = d.da;
      *v++ = d.db;
      *v++ = d.dtau;
    }
  }
  if (form_ != RowForm::kRatio) return true;
  const double p = end ? 1.0 : 2.0;
  const double scale = end ? tau[j] : tau[j] * tau[j];
  const int entries = BlendEntries(j);
  for (int kind = 0; kind < 2; ++kind) {
    double s_value;
    if (end) {
      s_value = kind == 0 ? ScaledEnd(t[seg], tau[j], length_[seg], ka_)
                          : ScaledEnd(t[seg], tau[j], angle_[seg], kalpha_);
    } else {
      s_value = kind == 0 ? VectorMiddle(t[j - 1], t[j], tau[j], step_exact_[j], step_exact_[j - 1],
                                         inv_four_ka2)
                          : VectorMiddle(t[j - 1], t[j], tau[j], turn_exact_[j], turn_exact_[j - 1],
                                         inv_four_kalpha2);
    }
    double* row = first + kind * entries;
    for (int e = 0; e < entries; ++e) row[e] /= scale;
    row[entries - 1] -= p * s_value / (scale * tau[j]);  // tau_j last
  }
  return true;
}

EvalStatus PathProblem::jacobian_values(std::span<const double> x,
                                        std::span<double> values) const {
  const double* t = x.data();
  const double* tau = x.data() + m_;
  for (int r = 0; r < 2 * m_; ++r) CapRowJacobian(r, values.data() + 2 * static_cast<std::size_t>(r));
  for (int j = 0; j <= m_; ++j)
    if (!BlendRowJacobian(t, tau, j, values.data() + BlendJacobianOffset(j)))
      return EvalStatus::kFailed;
  const std::size_t written = BlendJacobianOffset(m_) + 2 * static_cast<std::size_t>(BlendEntries(m_));
  return AllFinite(values.first(written)) ? EvalStatus::kOk : EvalStatus::kFailed;
}

EvalStatus PathProblem::jacobian_values_of_rows(std::span<const double> x,
                                                std::span<const int> rows,
                                                std::span<double> values) const {
  const double* t = x.data();
  const double* tau = x.data() + m_;
  int done = -1;
  for (int r : rows) {
    if (r < 0 || r >= num_constraints()) return EvalStatus::kFailed;
    if (r < 2 * m_) {
      if (form_ != RowForm::kPaper && !(t[CapSegment(r)] > 0.0)) return EvalStatus::kFailed;
      CapRowJacobian(r, values.data() + 2 * static_cast<std::size_t>(r));
      continue;
    }
    const int j = (r - 2 * m_) / 2;
    if (j == done) continue;
    double* v = values.data() + BlendJacobianOffset(j);
    if (!BlendRowJacobian(t, tau, j, v) ||
        !AllFinite(std::span<const double>(v, 2 * static_cast<std::size_t>(BlendEntries(j)))))
      return EvalStatus::kFailed;
    done = j;
  }
  return EvalStatus::kOk;
}

bool PathProblem::reset(std::span<double> x) const {
  double* tau = x.data() + m_;
  bool moved = false;
  const auto set = [&moved](double& target, double value) {
    if (target != value) {
      target = value;
      moved = true;
    }
  };
  // TauCap is written with the same expression as rows (19)/(20) (T/K) so
  // that the reset point satisfies them with exactly zero residual.
  for (int j = 0; j <= m_; ++j) set(tau[j], TauCap(x, j));
  return moved;
}

std::string PathProblem::name() const {
  return spec_.name.empty() ? std::string("luh-lin path")
                            : "luh-lin path: " + spec_.name;
}

std::string PathProblem::variable_name(int j) const {
  if (j >= 0 && j < m_) return "T" + std::to_string(j + 1);
  if (j >= m_ && j <= 2 * m_) return "tau" + std::to_string(j - m_);
  return Problem::variable_name(j);
}

std::string PathProblem::constraint_name(int i) const {
  if (i < 0 || i >= num_constraints()) return Problem::constraint_name(i);
  if (i < m_) return "(19)[i=" + std::to_string(i + 1) + "]";
  if (i < 2 * m_) return "(20)[j=" + std::to_string(i - m_) + "]";
  const int j = (i - 2 * m_) / 2;
  const bool angular = (i - 2 * m_) % 2 == 1;
  if (j == 0) return angular ? "(39)" : "(31)";
  if (j == m_) return angular ? "(40)" : "(32)";
  return (angular ? "(38)[i=" : "(30)[i=") + std::to_string(j) + "]";
}

void PathProblem::RequireFullSize(std::size_t size, const char* who) const {
  if (size != static_cast<std::size_t>(num_variables())) {
    throw std::invalid_argument(std::string("PathProblem::") + who + ": expected " +
                                std::to_string(num_variables()) + " values, got " +
                                std::to_string(size));
  }
}

Schedule PathProblem::ToSchedule(std::span<const double> x) const {
  RequireFullSize(x.size(), "ToSchedule");
  Schedule s;
  s.segment_times.assign(x.begin(), x.begin() + m_);
  s.blend_half_times.assign(x.begin() + m_, x.end());
  return s;
}

std::vector<double> PathProblem::FromSchedule(const Schedule& s) const {
  if (s.segment_times.size() != static_cast<std::size_t>(m_) ||
      s.blend_half_times.size() != static_cast<std::size_t>(m_ + 1)) {
    throw std::invalid_argument(
        "PathProblem::FromSchedule: expected " + std::to_string(m_) +
        " segment times and " + std::to_string(m_ + 1) +
        " blend half-times, got " + std::to_string(s.segment_times.size()) +
        " and " + std::to_string(s.blend_half_times.size()));
  }
  std::vector<double> x;
  x.reserve(static_cast<std::size_t>(num_variables()));
  x.insert(x.end(), s.segment_times.begin(), s.segment_times.end());
  x.insert(x.end(), s.blend_half_times.begin(), s.blend_half_times.end());
  return x;
}

void PathProblem::BlendAccelerations(std::span<const double> x, int j,
                                     double& linear, double& angular) const {
  // v^j and v^{j+1} with v^0 = v^{m+1} = 0 (the hand starts and ends at
  // rest); forming the difference of vectors avoids the cancellation in
  // T^2 D^2 + T^2 D^2 - 2 T T C when consecutive velocities nearly agree.
  // (In long double, as VectorMiddle, for the same cancellation.)
  long double dv2 = 0.0L, dw2 = 0.0L;
  for (int k = 0; k < 3; ++k) {
    long double dv = 0.0L, dw = 0.0L;
    if (j < m_) {
      dv += step_exact_[j][k] / x[j];
      dw += turn_exact_[j][k] / x[j];
    }
    if (j > 0) {
      dv -= step_exact_[j - 1][k] / x[j - 1];
      dw -= turn_exact_[j - 1][k] / x[j - 1];
    }
    dv2 += dv * dv;
    dw2 += dw * dw;
  }
  const double tau = x[m_ + j];
  const auto acceleration = [tau](long double change2) {
    if (change2 == 0.0L) return 0.0;
    return tau > 0.0 ? static_cast<double>(std::sqrt(change2) / (2.0L * tau)) : kInfinity;
  };
  linear = acceleration(dv2);
  angular = acceleration(dw2);
}

Schedule PathProblem::FeasibleStart() const {
  // A floor keeps every T_i > 0 even if a bound underflows.
  constexpr double kTimeFloor = 1e-9;
  // Each blend ends at or below this share of its acceleration limits.
  constexpr double kTarget = 0.99;
  constexpr double kGrowth = 1.25;
  // Local passes before the global fallback (collinear runs need a few).
  constexpr int kMaxSweeps = 100;

  std::vector<double> x(static_cast<std::size_t>(num_variables()));
  for (int i = 0; i < m_; ++i) x[i] = std::max(time_lower_[i], kTimeFloor);
  (void)reset(x);
  const auto blend_ratio = [&](int j) {
    double linear = 0.0, angular = 0.0;
    BlendAccelerations(x, j, linear, angular);
    return std::max(linear / ka_, angular / kalpha_);
  };
  // tau_j as reset() writes it (rows (19), (20) hold with zero residual).
  const auto set_tau = [&](int j) {
    if (j >= 0 && j <= m_) x[m_ + j] = TauCap(x, j);
  };

  // Local repair: a blend over its limits raises the shorter of its two
  // segment times to a common t (the longer one is left alone: tau is
  // capped by the shorter, rows (19)/(20)), with t found by
  // t <- t sqrt(ratio(t) / target), exact when the velocity change falls
  // like 1/t. So each corner gets only the time it needs and one tight
  // corner no longer slows the whole path (as one global factor did).
  // Raising one side can increase a neighbour's velocity change (nearly
  // collinear runs), hence the sweeps; T only ever grows.
  const auto raise = [&](int j, double t) {
    if (j > 0) x[j - 1] = std::max(x[j - 1], t);
    if (j < m_) x[j] = std::max(x[j], t);
    for (int b = j - 1; b <= j + 1; ++b) set_tau(b);
  };
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    bool changed = false;
    for (int j = 0; j <= m_; ++j) {
      double ratio = blend_ratio(j);
      if (!(ratio > kTarget)) continue;
      double t = j == 0 ? x[0] : j == m_ ? x[m_ - 1] : std::min(x[j - 1], x[j]);
      for (int it = 0; it < 6 && ratio > kTarget; ++it) {
        t *= std::sqrt(ratio / kTarget) * (1.0 + 1e-6);
        raise(j, t);
        ratio = blend_ratio(j);
      }
      changed = true;
    }
    if (!changed) break;
  }

  // Fallback (and guarantee): scale everything together by the least power
  // of 1.25 that leaves every blend at or below the target; accelerations
  // fall like 1/s^2, and rounding may leave it one step short.
  const auto worst_ratio = [&]() {
    double worst = 0.0;
    for (int j = 0; j <= m_; ++j) worst = std::max(worst, blend_ratio(j));
    return worst;
  };
  const double ratio = worst_ratio();
  if (ratio > kTarget) {
    const std::vector<double> local(x.begin(), x.begin() + m_);
    const auto build = [&](double scale) {
      for (int i = 0; i < m_; ++i) x[i] = local[i] * scale;
      (void)reset(x);
    };
    const double steps =
        std::ceil(std::log(ratio / kTarget) / (2.0 * std::log(kGrowth)));
    double scale = std::pow(kGrowth, std::max(0.0, steps));
    build(scale);
    for (int guard = 0; guard < 64 && worst_ratio() > kTarget; ++guard) {
      scale *= kGrowth;
      build(scale);
    }
  }
  // The repair above slows a short segment down to its neighbour's time,
  // which can put it on the slow branch of its blends (see
  // JumpToFastBranches); on the 1e5-segment seed-1 path nine such segments
  // stayed there to the end, 7e-6 above Ipopt's ET.
  if (branch_jumps_) (void)JumpToFastBranches(x, kTarget);
  return ToSchedule(x);
}

int PathProblem::JumpToFastBranches(std::span<double> x, double max_ratio) const {
  RequireFullSize(x.size(), "JumpToFastBranches");
  int moved = 0;
  WindowScratch scratch;
  for (int i = 0; i < m_; ++i) {
    for (int width = 1; width <= kMaxJumpWidth && i + width <= m_; ++width) {
      if (JumpWindow(x, i, width, max_ratio, scratch)) {
        ++moved;
        break;
      }
    }
  }
  return moved;
}

double PathProblem::TauCap(std::span<const double> x, int j) const {
  if (j == 0) return x[0] / k_;
  if (j == m_) return x[m_ - 1] / k_;
  return std::min(x[j - 1], x[j]) / k_;
}

bool PathProblem::BlendWithin(std::span<const double> x, int j, double max_ratio) const {
  double linear = 0.0, angular = 0.0;
  BlendAccelerations(x, j, linear, angular);
  return linear <= max_ratio * ka_ && angular <= max_ratio * kalpha_;
}

bool PathProblem::JumpWindow(std::span<double> x, int first, int width, double max_ratio,
                             WindowScratch& scratch) const {
  // Candidate factors s < 1 for the window's times: a geometric grid from
  // the lowest factor the lower bounds allow up to 1, plus the factors at
  // which an end segment's speed (linear or angular) equals its outer
  // neighbour's, where the end blend needs the least time.
  constexpr int kGrid = 32;
  constexpr int kBisections = 60;
  const int last = first + width - 1;
  std::vector<double>& now = scratch.times;
  std::vector<double>& tau = scratch.taus;
  now.assign(x.begin() + first, x.begin() + last + 1);
  tau.assign(x.begin() + m_ + first, x.begin() + m_ + last + 2);
  double lowest = 0.0;
  for (int k = first; k <= last; ++k) {
    if (!(time_lower_[k] > 0.0)) return false;
    lowest = std::max(lowest, time_lower_[k] / x[k]);
  }
  if (!(lowest < 1.0 - 1e-6)) return false;
  // Only the window's times and the blends at and inside its ends change;
  // their tau go to their caps, the most time the blends may have.
  const auto feasible_at = [&](double factor) {
    for (int k = first; k <= last; ++k) x[k] = factor * now[k - first];
    for (int j = first; j <= last + 1; ++j) x[m_ + j] = TauCap(x, j);
    for (int j = first; j <= last + 1; ++j)
      if (!BlendWithin(x, j, max_ratio)) return false;
    return true;
  };
  std::vector<double>& candidates = scratch.candidates;
  candidates.clear();
  const double step = std::pow(1.0 / lowest, 1.0 / kGrid);
  double factor = lowest;
  for (int k = 0; k < kGrid; ++k, factor *= step) candidates.push_back(factor);
  const auto speed_match = [&](double length, double time, double outer_length,
                               double outer_time) {
    if (outer_length > 0.0 && time > 0.0) {
      const double match = length * outer_time / (outer_length * time);
      if (match > lowest && match < 1.0) candidates.push_back(match);
    }
  };
  if (first > 0) {
    speed_match(length_[first], now.front(), length_[first - 1], x[first - 1]);
    speed_match(angle_[first], now.front(), angle_[first - 1], x[first - 1]);
  }
  if (last + 1 < m_) {
    speed_match(length_[last], now.back(), length_[last + 1], x[last + 1]);
    speed_match(angle_[last], now.back(), angle_[last + 1], x[last + 1]);
  }
  std::sort(candidates.begin(), candidates.end());
  // A blend inside the window (between two of its segments) has its
  // velocity change scaled by 1/factor and its tau, at its cap, by factor:
  // its accelerations go as 1/factor^2, so no factor below
  // sqrt(acceleration at factor 1 / allowed) is feasible. Those candidates
  // are not tried (with a margin far above rounding, so the answer is the
  // same): at 1e5 segments the windows of 2 and 3 segments were two thirds
  // of the hook's 1.3 s.
  double least = 0.0;
  for (int j = first + 1; j <= last; ++j) {
    const double kept = x[m_ + j];
    x[m_ + j] = TauCap(x, j);
    double linear = 0.0, angular = 0.0;
    BlendAccelerations(x, j, linear, angular);
    x[m_ + j] = kept;
    least = std::max({least, std::sqrt(linear / (max_ratio * ka_)),
                      std::sqrt(angular / (max_ratio * kalpha_))});
  }
  least *= 1.0 - 1e-9;
  // The lowest feasible candidate, and whether an infeasible one lies
  // between it and the current times: only then is it another branch (a
  // lower time connected to the current one is the optimizer's to find).
  std::size_t lowest_feasible = candidates.size();
  for (std::size_t k = 0; k < candidates.size(); ++k)
    if (!(candidates[k] < least) && feasible_at(candidates[k])) {
      lowest_feasible = k;
      break;
    }
  bool gap = false;
  for (std::size_t k = lowest_feasible + 1; k < candidates.size() && !gap; ++k)
    gap = !feasible_at(candidates[k]);
  if (!gap) {
    std::copy(now.begin(), now.end(), x.begin() + first);
    std::copy(tau.begin(), tau.end(), x.begin() + m_ + first);
    return false;
  }
  // Down to the edge of that branch (the lower bounds, or an infeasible
  // factor below it).
  double feasible = candidates[lowest_feasible];
  if (lowest_feasible > 0) {
    double infeasible = candidates[lowest_feasible - 1];
    for (int b = 0; b < kBisections; ++b) {
      const double mid = 0.5 * (infeasible + feasible);
      if (mid <= infeasible || mid >= feasible) break;
      (feasible_at(mid) ? feasible : infeasible) = mid;
    }
  }
  (void)feasible_at(feasible);
  return true;
}

int PathProblem::SearchNeighbourhoods(std::span<double> x, double max_ratio) const {
  RequireFullSize(x.size(), "SearchNeighbourhoods");
  int moved = 0;
  for (int i = 0; i < m_; ++i) {
    // Only a segment shorter than its neighbours caps both of its blends'
    // tau: the case where slowing a neighbour can let it speed up.
    if (i > 0 && !(x[i] < x[i - 1])) continue;
    if (i + 1 < m_ && !(x[i] < x[i + 1])) continue;
    if (SearchNeighbourhood(x, i, max_ratio)) ++moved;
  }
  return moved;
}

bool PathProblem::SearchNeighbourhood(std::span<double> x, int i, double max_ratio) const {
  constexpr int kMiddleDown = 12;  // grid points below T_i
  constexpr int kMiddleUp = 4;     // and above it, up to kMiddleTop T_i
  constexpr double kMiddleTop = 1.5;
  constexpr int kSideGrid = 8;
  // Bisections of a neighbour's edge while the grid of T_i is scanned (a
  // relative accuracy of about 1e-5), and for the best T_i.
  constexpr int kScanBisections = 14;
  constexpr int kBisections = 40;
  const bool has_left = i > 0;
  const bool has_right = i + 1 < m_;
  if (!has_left && !has_right) return false;
  const int first_segment = has_left ? i - 1 : i;
  const int last_segment = has_right ? i + 1 : i;
  const int first_blend = std::max(0, i - 1);
  const int last_blend = std::min(m_, i + 2);
  std::array<double, 3> times{};
  std::array<double, 4> taus{};
  for (int k = first_segment; k <= last_segment; ++k) times[k - first_segment] = x[k];
  for (int j = first_blend; j <= last_blend; ++j) taus[j - first_blend] = x[m_ + j];
  // The objective's part that the window changes: its times and the end
  // blends' tau if the window holds an end of the path.
  const auto window_cost = [&]() {
    double sum = 0.0;
    for (int k = first_segment; k <= last_segment; ++k) sum += x[k];
    if (first_blend == 0) sum += x[m_];
    if (last_blend == m_) sum += x[2 * m_];
    return sum;
  };
  const double current_cost = window_cost();
  const auto restore = [&]() {
    for (int k = first_segment; k <= last_segment; ++k) x[k] = times[k - first_segment];
    for (int j = first_blend; j <= last_blend; ++j) x[m_ + j] = taus[j - first_blend];
  };
  const auto blends_within = [&](int from, int to) {
    for (int j = from; j <= to; ++j) {
      x[m_ + j] = TauCap(x, j);
      if (!BlendWithin(x, j, max_ratio)) return false;
    }
    return true;
  };
  // The lowest feasible time of neighbour k (blends from..to) in
  // [lower bound, cap], T_i as x holds it; x[k] is left there. NaN if none.
  const auto lowest_side = [&](int k, int from, int to, double cap, bool refine) {
    const double low = std::max(time_lower_[k], 1e-12 * cap);
    const auto feasible_at = [&](double t) {
      x[k] = t;
      return blends_within(from, to);
    };
    double previous = low, found = kInfinity;
    if (feasible_at(low)) {
      found = low;
    } else {
      const double step = std::pow(cap / low, 1.0 / kSideGrid);
      double t = low;
      for (int g = 1; g <= kSideGrid; ++g) {
        t = g == kSideGrid ? cap : t * step;
        if (feasible_at(t)) {
          found = t;
          break;
        }
        previous = t;
      }
      // The current time is always a candidate (feasible at the current T_i).
      const double now = times[k - first_segment];
      if (now < found && now <= cap && now > previous && feasible_at(now)) found = now;
      if (found < kInfinity) {
        for (int b = 0; b < (refine ? kBisections : kScanBisections); ++b) {
          const double mid = 0.5 * (previous + found);
          if (mid <= previous || mid >= found) break;
          (feasible_at(mid) ? found : previous) = mid;
        }
      }
    }
    if (!(found < kInfinity)) return std::numeric_limits<double>::quiet_NaN();
    (void)feasible_at(found);
    return found;
  };
  const double middle_now = times[i - first_segment];
  const double middle_low = time_lower_[i];
  // Evaluates the window with T_i = t: both neighbours at their lowest
  // times; returns the window's cost, or +inf if infeasible.
  const auto evaluate = [&](double t, bool refine) {
    restore();
    x[i] = t;
    if (!has_left && !blends_within(i, i)) return kInfinity;
    if (!has_right && !blends_within(i + 1, i + 1)) return kInfinity;
    const double gain = std::max(0.0, middle_now - t);
    if (has_left) {
      const double cap = times[0] + gain;
      if (std::isnan(lowest_side(i - 1, i - 1, i, cap, refine))) return kInfinity;
    }
    if (has_right) {
      const double cap = times[last_segment - first_segment] + gain;
      if (std::isnan(lowest_side(i + 1, i + 1, i + 2, cap, refine))) return kInfinity;
    }
    return window_cost();
  };
  double best_t = middle_now, best_cost = current_cost;
  if (middle_low > 0.0 && middle_low < middle_now) {
    const double down = std::pow(middle_now / middle_low, 1.0 / kMiddleDown);
    double t = middle_low;
    for (int g = 0; g < kMiddleDown; ++g, t *= down) {
      const double cost = evaluate(t, false);
      if (cost < best_cost) best_cost = cost, best_t = t;
    }
  }
  {
    const double up = std::pow(kMiddleTop, 1.0 / kMiddleUp);
    double t = middle_now;
    for (int g = 0; g < kMiddleUp; ++g) {
      t *= up;
      const double cost = evaluate(t, false);
      if (cost < best_cost) best_cost = cost, best_t = t;
    }
  }
  if (best_t != middle_now) {
    const double cost = evaluate(best_t, true);
    if (cost < current_cost - 1e-9 * current_cost) return true;
  }
  restore();
  return false;
}

bool PathProblem::leave_local_minimum(std::span<double> x) const {
  if (!branch_jumps_) return false;
  const int jumped = JumpToFastBranches(x, 1.0);
  return SearchNeighbourhoods(x, 1.0) + jumped > 0;
}

double PathProblem::MaxRelativeViolation(std::span<const double> x,
                                         std::string* where) const {
  RequireFullSize(x.size(), "MaxRelativeViolation");
  double worst = 0.0;
  std::string worst_name;
  const auto consider = [&](double violation, auto&& name) {
    if (std::isnan(violation)) violation = kInfinity;
    if (violation > worst) {
      worst = violation;
      if (where != nullptr) worst_name = name();
    }
  };
  for (double value : x) {
    if (!std::isfinite(value)) {
      if (where != nullptr) *where = "non-finite x";
      return kInfinity;
    }
  }
  for (int i = 0; i < m_; ++i) {
    if (!(x[i] > 0.0)) {
      if (where != nullptr) *where = variable_name(i) + " <= 0";
      return kInfinity;
    }
    consider((time_lower_[i] - x[i]) / time_lower_[i],
             [&] { return variable_name(i) + " lower bound"; });
  }
  for (int j = 0; j <= m_; ++j) {
    double neighbour = 0.0;
    if (j > 0) neighbour = std::max(neighbour, x[j - 1]);
    if (j < m_) neighbour = std::max(neighbour, x[j]);
    consider(-x[m_ + j] / (neighbour / k_),
             [&] { return variable_name(m_ + j) + " >= 0"; });
  }
  for (int i = 1; i <= m_; ++i) {  // (19)
    const double cap = x[i - 1] / k_;
    consider((x[m_ + i] - cap) / cap, [&] { return constraint_name(i - 1); });
  }
  for (int j = 0; j < m_; ++j) {  // (20)
    const double cap = x[j] / k_;
    consider((x[m_ + j] - cap) / cap, [&] { return constraint_name(m_ + j); });
  }
  for (int j = 0; j <= m_; ++j) {
    double linear = 0.0, angular = 0.0;
    BlendAccelerations(x, j, linear, angular);
    consider((linear - ka_) / ka_,
             [&] { return constraint_name(linear_acceleration_row(j)); });
    consider((angular - kalpha_) / kalpha_,
             [&] { return constraint_name(angular_acceleration_row(j)); });
  }
  if (where != nullptr) *where = worst_name;
  return worst;
}

}  // namespace slp::path
