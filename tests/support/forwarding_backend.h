// tests/support/forwarding_backend.h — CLP behind a shell that forwards
// every LpBackend call, for tests that inject behaviour into one or two of
// them (a leaky primal, recorded values, failures) and override only those.
#pragma once

#include <memory>
#include <span>
#include <string>

#include "slp/lp_backend.h"

namespace slp::testing {

class ForwardingBackend : public LpBackend {
 public:
  ForwardingBackend() : real_(MakeClpBackend()) {}
  bool Load(const LpModel& m) override { return real_->Load(m); }
  bool SetObjective(std::span<const double> c) override { return real_->SetObjective(c); }
  bool SetColumnBounds(std::span<const double> l, std::span<const double> u) override {
    return real_->SetColumnBounds(l, u);
  }
  bool SetRowBounds(std::span<const double> l, std::span<const double> u) override {
    return real_->SetRowBounds(l, u);
  }
  bool SetMatrixValues(std::span<const int> p, std::span<const double> v) override {
    return real_->SetMatrixValues(p, v);
  }
  LpStatus Solve(const LpSolveOptions& options) override { return real_->Solve(options); }
  std::span<const double> primal() const override { return real_->primal(); }
  std::span<const double> row_duals() const override { return real_->row_duals(); }
  std::span<const double> reduced_costs() const override { return real_->reduced_costs(); }
  double objective_value() const override { return real_->objective_value(); }
  int iterations() const override { return real_->iterations(); }
  LpBasis SaveBasis() const override { return real_->SaveBasis(); }
  bool RestoreBasis(const LpBasis& b) override { return real_->RestoreBasis(b); }
  const std::string& last_error() const override { return real_->last_error(); }
  std::string name() const override { return "forwarding-" + real_->name(); }

 private:
  std::unique_ptr<LpBackend> real_;
};

}  // namespace slp::testing
