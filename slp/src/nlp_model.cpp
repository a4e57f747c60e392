// nlp_model.cpp — validation, evaluation and feasibility of a Problem.
#include "nlp_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <sstream>
#include <unordered_set>

namespace slp::internal {
namespace {

class ScopedTimer {
 public:
  explicit ScopedTimer(double& sink)
      : sink_(sink), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    sink_ += std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                           start_)
                 .count();
  }

 private:
  double& sink_;
  std::chrono::steady_clock::time_point start_;
};

bool AllFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(),
                     [](double a) { return std::isfinite(a); });
}

}  // namespace

NlpModel::NlpModel(const Problem& problem, const FeasibilityTolerance& tol)
    : problem_(problem), tol_(tol) {
  try {
    error_ = Validate();
  } catch (const std::exception& e) {
    error_ = std::string("problem threw during set-up: ") + e.what();
  }
}

std::string NlpModel::Validate() {
  n_ = problem_.num_variables();
  m_ = problem_.num_constraints();
  if (n_ <= 0) return "num_variables() must be positive, got " + std::to_string(n_);
  if (m_ < 0) return "num_constraints() must be >= 0, got " + std::to_string(m_);
  xl_.assign(n_, -kInfinity);
  xu_.assign(n_, kInfinity);
  gl_.assign(m_, -kInfinity);
  gu_.assign(m_, kInfinity);
  problem_.variable_bounds(xl_, xu_);
  problem_.constraint_bounds(gl_, gu_);
  for (int j = 0; j < n_; ++j) {
    if (std::isnan(xl_[j]) || std::isnan(xu_[j]) || xl_[j] > xu_[j] ||
        xl_[j] == kInfinity || xu_[j] == -kInfinity) {
      std::ostringstream s;
      s << "variable " << problem_.variable_name(j) << " has invalid bounds ["
        << xl_[j] << ", " << xu_[j] << "]";
      return s.str();
    }
  }
  lower_open_.assign(n_, 0);
  for (int j = 0; j < n_; ++j)
    lower_open_[j] = std::isfinite(xl_[j]) && problem_.lower_bound_is_open(j);
  for (int i = 0; i < m_; ++i) {
    if (std::isnan(gl_[i]) || std::isnan(gu_[i]) || gl_[i] > gu_[i] ||
        gl_[i] == kInfinity || gu_[i] == -kInfinity) {
      std::ostringstream s;
      s << "constraint " << problem_.constraint_name(i) << " has invalid bounds ["
        << gl_[i] << ", " << gu_[i] << "]";
      return s.str();
    }
  }
  pattern_ = problem_.jacobian_structure();
  if (pattern_.rows.size() != pattern_.cols.size()) {
    return "jacobian_structure(): rows and cols have different lengths (" +
           std::to_string(pattern_.rows.size()) + " vs " +
           std::to_string(pattern_.cols.size()) + ")";
  }
  const std::size_t nnz = pattern_.size();
  std::unordered_set<long long> seen;
  seen.reserve(nnz * 2);
  std::vector<int> count(m_ + 1, 0);
  for (std::size_t k = 0; k < nnz; ++k) {
    const int r = pattern_.rows[k], c = pattern_.cols[k];
    if (r < 0 || r >= m_ || c < 0 || c >= n_) {
      return "jacobian_structure(): entry " + std::to_string(k) + " = (" +
             std::to_string(r) + ", " + std::to_string(c) +
             ") is outside the " + std::to_string(m_) + " x " +
             std::to_string(n_) + " Jacobian";
    }
    if (!seen.insert(static_cast<long long>(r) * n_ + c).second) {
      return "jacobian_structure(): duplicate entry (" + std::to_string(r) +
             ", " + std::to_string(c) + ")";
    }
    ++count[r + 1];
  }
  row_entry_start_.assign(m_ + 1, 0);
  for (int i = 0; i < m_; ++i) row_entry_start_[i + 1] = row_entry_start_[i] + count[i + 1];
  row_entries_.assign(nnz, 0);
  std::vector<int> fill(row_entry_start_.begin(), row_entry_start_.end() - 1);
  for (std::size_t k = 0; k < nnz; ++k) row_entries_[fill[pattern_.rows[k]]++] = static_cast<int>(k);

  row_linear_.assign(m_, 0);
  num_nonlinear_rows_ = 0;
  for (int i = 0; i < m_; ++i) {
    row_linear_[i] = problem_.constraint_is_linear(i) ? 1 : 0;
    if (!row_linear_[i]) ++num_nonlinear_rows_;
  }
  objective_linear_ = problem_.objective_is_linear();
  return "";
}

std::vector<double> NlpModel::StartPoint() const {
  std::vector<double> x(n_, 0.0);
  bool given = false;
  try {
    given = problem_.start_point(x);
  } catch (const std::exception&) {
    given = false;
  }
  if (!given) std::fill(x.begin(), x.end(), 0.0);
  for (double& v : x)
    if (!std::isfinite(v)) v = 0.0;
  ProjectOnBounds(x);
  return x;
}

NlpModel::KktTimer::KktTimer(const NlpModel& model)
    : model_(model),
      outermost_(model.kkt_depth_++ == 0),
      eval_start_(model.eval_seconds_),
      start_(std::chrono::steady_clock::now()) {}

NlpModel::KktTimer::~KktTimer() {
  --model_.kkt_depth_;
  if (!outermost_) return;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  model_.kkt_seconds_ += std::max(0.0, wall - (model_.eval_seconds_ - eval_start_));
}

bool NlpModel::EvaluateValues(EvaluatedPoint& p) const {
  ScopedTimer timer(eval_seconds_);
  ++evaluations_;
  p.has_values = false;
  p.has_derivatives = false;
  p.g.resize(m_);
  try {
    if (problem_.objective(p.x, p.f) != EvalStatus::kOk) return false;
    if (m_ > 0 && problem_.constraints(p.x, p.g) != EvalStatus::kOk) return false;
  } catch (const std::exception&) {
    return false;
  }
  if (!std::isfinite(p.f) || !AllFinite(p.g)) return false;
  p.has_values = true;
  return true;
}

bool NlpModel::EvaluateDerivatives(EvaluatedPoint& p) const {
  ScopedTimer timer(eval_seconds_);
  p.has_derivatives = false;
  p.gradient.resize(n_);
  p.jacobian.resize(pattern_.size());
  try {
    if (problem_.objective_gradient(p.x, p.gradient) != EvalStatus::kOk) return false;
    if (!p.jacobian.empty() &&
        problem_.jacobian_values(p.x, p.jacobian) != EvalStatus::kOk)
      return false;
  } catch (const std::exception&) {
    return false;
  }
  if (!AllFinite(p.gradient) || !AllFinite(p.jacobian)) return false;
  p.has_derivatives = true;
  return true;
}

double NlpModel::Tolerance(double bound) const {
  return tol_.absolute + tol_.relative * std::max(1.0, std::abs(bound));
}

double NlpModel::RowViolation(int i, double gi) const {
  if (gi < gl_[i]) return gl_[i] - gi;
  if (gi > gu_[i]) return gi - gu_[i];
  return 0.0;
}

bool NlpModel::RowFeasible(int i, double gi) const {
  if (gi < gl_[i]) return gl_[i] - gi <= Tolerance(gl_[i]);
  if (gi > gu_[i]) return gi - gu_[i] <= Tolerance(gu_[i]);
  return true;
}

double NlpModel::MaxViolation(const EvaluatedPoint& p) const {
  double v = 0.0;
  for (int i = 0; i < m_; ++i) v = std::max(v, RowViolation(i, p.g[i]));
  for (int j = 0; j < n_; ++j) {
    v = std::max(v, xl_[j] - p.x[j]);
    v = std::max(v, p.x[j] - xu_[j]);
  }
  return v;
}

double NlpModel::L1Violation(const EvaluatedPoint& p) const {
  double v = 0.0;
  for (int i = 0; i < m_; ++i) v += RowViolation(i, p.g[i]);
  return v;
}

bool NlpModel::IsFeasible(const EvaluatedPoint& p) const {
  if (!p.has_values) return false;
  for (int j = 0; j < n_; ++j) {
    if (p.x[j] < xl_[j] - Tolerance(xl_[j])) return false;
    if (p.x[j] > xu_[j] + Tolerance(xu_[j])) return false;
  }
  for (int i = 0; i < m_; ++i)
    if (!RowFeasible(i, p.g[i])) return false;
  return true;
}

void NlpModel::ViolatedRows(const EvaluatedPoint& p, std::vector<int>& rows) const {
  rows.clear();
  for (int i = 0; i < m_; ++i)
    if (!RowFeasible(i, p.g[i])) rows.push_back(i);
}

void NlpModel::ProjectOnBounds(std::vector<double>& x) const {
  for (int j = 0; j < n_; ++j) x[j] = std::clamp(x[j], xl_[j], xu_[j]);
}

}  // namespace slp::internal
