#include "critic/progress_estimator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace evolve {

ProgressOptions ProgressOptions::FromName(const std::string& name) {
  ProgressOptions o;
  if (name == "interval") {
    o.strategy = ProgressStrategy::kInterval;
  } else if (name == "interval-paper-literal") {
    o.strategy = ProgressStrategy::kIntervalPaperLiteral;
  } else if (name == "vanilla") {
    o.strategy = ProgressStrategy::kVanilla;
  } else if (name == "binary") {
    o.strategy = ProgressStrategy::kBinary;
  } else if (name == "interval-start-check") {
    o.strategy = ProgressStrategy::kIntervalStartCheck;
  } else if (name.rfind("interval-start-check-", 0) == 0) {
    o.strategy = ProgressStrategy::kIntervalStartCheck;
    const std::string pct = name.substr(21);
    char* end = nullptr;
    const long p = std::strtol(pct.c_str(), &end, 10);
    if (pct.empty() || *end != '\0' || p < 1 || p > 100)
      throw std::invalid_argument("interval-start-check-P needs P, the look's threshold in percent, in [1, 100], got '" +
                                  name + "'");
    o.look_tau = p / 100.0;
  } else if (name.rfind("uniform-", 0) == 0) {
    o.strategy = ProgressStrategy::kUniformK;
    char* end = nullptr;
    const long k = std::strtol(name.c_str() + 8, &end, 10);
    if (*end != '\0' || k < 2 || k > 64) throw std::invalid_argument("uniform-k needs k in [2, 64], got '" + name + "'");
    o.k = static_cast<int>(k);
  } else {
    throw std::invalid_argument("unknown progress strategy '" + name +
                                "'; accepted: interval, interval-paper-literal, vanilla, uniform-K, binary, interval-start-check, "
                                "interval-start-check-P");
  }
  return o;
}

std::string ProgressOptions::Name() const {
  switch (strategy) {
    case ProgressStrategy::kInterval: return "interval";
    case ProgressStrategy::kIntervalPaperLiteral: return "interval-paper-literal";
    case ProgressStrategy::kVanilla: return "vanilla";
    case ProgressStrategy::kUniformK: return "uniform-" + std::to_string(k);
    case ProgressStrategy::kBinary: return "binary";
    case ProgressStrategy::kIntervalStartCheck:
      return look_tau > 0 ? "interval-start-check-" + std::to_string(static_cast<int>(std::lround(100 * look_tau)))
                          : "interval-start-check";
  }
  return "?";
}

ProgressEstimator::ProgressEstimator(ProgressOptions o) : options_(o) {
  if (o.delta_check <= 0 || o.delta_milestone <= 0 || o.delta_milestone % o.delta_check != 0) {
    throw std::invalid_argument("delta_milestone must be a positive multiple of delta_check, got " +
                                std::to_string(o.delta_milestone) + " and " + std::to_string(o.delta_check));
  }
  if (!(o.tau > 0 && o.tau <= 1)) throw std::invalid_argument("tau must be in (0, 1], got " + std::to_string(o.tau));
  if (o.strategy == ProgressStrategy::kUniformK && o.k < 2) throw std::invalid_argument("uniform-k needs k >= 2");
  if (o.done_checks < 1 || o.done_checks > 16)
    throw std::invalid_argument("done_checks must be in [1, 16], got " + std::to_string(o.done_checks));
}

double ProgressEstimator::Track(int t, double c) {
  latest_ = Accumulate(v_, c);
  if (t % options_.delta_milestone == 0) {
    milestones_.push_back(t);
    v_ = latest_;
  }
  return latest_;
}

double ProgressEstimator::Accumulate(double v, double c) {
  return std::clamp(v + (100.0 - v) * std::clamp(c, -100.0, 100.0) / 100.0, 0.0, 100.0);
}

std::vector<std::pair<int, int>> ProgressEstimator::Queries(int t) const {
  if (done_ || t <= 0 || t % options_.delta_check != 0) return {};
  switch (options_.strategy) {
    case ProgressStrategy::kVanilla: return {{0, t}};
    case ProgressStrategy::kUniformK: {
      std::vector<std::pair<int, int>> q;
      int prev = 0;
      for (int i = 1; i < options_.k; ++i) {
        const int stride = std::max(1, options_.frame_stride);
        const int f = i == options_.k - 1 ? t
                                          : stride * static_cast<int>(std::lround(static_cast<double>(i) * t /
                                                                                  (options_.k - 1) / stride));
        q.push_back({prev, f});
        prev = f;
      }
      return q;
    }
    case ProgressStrategy::kIntervalStartCheck:
      // A candidate finish (the last check passed tau) is also looked at from the start.
      if (passed_ > 0) return {{milestones_.back(), t}, {0, t}};
      return {{milestones_.back(), t}};
    default: return {{milestones_.back(), t}};
  }
}

bool ProgressEstimator::Update(int t, const std::vector<double>& c) {
  const auto q = Queries(t);
  if (q.empty()) return done_;
  if (c.size() != q.size()) {
    throw std::invalid_argument("expected " + std::to_string(q.size()) + " critic values at step " +
                                std::to_string(t) + ", got " + std::to_string(c.size()));
  }
  calls_ += static_cast<int>(c.size());
  const double tau = 100.0 * options_.tau;
  // True once the estimate has passed tau on done_checks consecutive checks.
  auto confirmed = [&](bool passes) {
    passed_ = passes ? passed_ + 1 : 0;
    return passed_ >= options_.done_checks;
  };
  switch (options_.strategy) {
    case ProgressStrategy::kVanilla:
      latest_ = std::clamp(c[0], 0.0, 100.0);
      v_ = latest_;
      done_ = confirmed(latest_ > tau);
      break;
    case ProgressStrategy::kUniformK: {
      double v = 0;
      for (double ci : c) v = Accumulate(v, ci);
      latest_ = v_ = v;
      done_ = confirmed(v > tau);
      break;
    }
    case ProgressStrategy::kIntervalStartCheck: {
      const double tentative = Track(t, c[0]);
      const bool looked = c.size() == 2;  // this check confirms a candidate
      const double look_tau = options_.look_tau > 0 ? 100.0 * options_.look_tau : tau;
      if (looked && !(c[1] > look_tau)) {
        // The direct look disagrees: it is believed, and accumulation goes on from it.
        v_ = latest_ = std::clamp(c[1], 0.0, 100.0);
        if (milestones_.back() != t) milestones_.push_back(t);
        passed_ = 0;
        break;
      }
      // A look is asked only after a check that passed, so a look that passes makes two.
      if (confirmed(tentative > tau) && looked) {
        v_ = tentative;
        done_ = true;
      }
      break;
    }
    case ProgressStrategy::kInterval:
    case ProgressStrategy::kBinary:
    case ProgressStrategy::kIntervalPaperLiteral: {
      const double tentative = Track(t, c[0]);
      const bool literal = options_.strategy == ProgressStrategy::kIntervalPaperLiteral;
      if (confirmed((literal ? v_ : tentative) > tau)) {
        v_ = tentative;
        done_ = true;
      }
      break;
    }
  }
  trace_.push_back(v_ / 100.0);
  const double best = std::max(latest_, v_);
  if (best > peak_) {
    peak_ = best;
    peak_step_ = t;
  }
  return done_;
}

double ProgressEstimator::progress() const { return v_ / 100.0; }

double ProgressEstimator::reward() const {
  if (options_.strategy == ProgressStrategy::kBinary) return done_ ? 1.0 : 0.0;
  return v_ / 100.0;
}

int RunProgressEstimator(ProgressEstimator* e, int horizon, const std::function<double(int, int)>& critic) {
  for (int t = 1; t <= horizon; ++t) {
    const auto q = e->Queries(t);
    if (q.empty()) continue;
    std::vector<double> c;
    for (const auto& [a, b] : q) c.push_back(critic(a, b));
    if (e->Update(t, c)) return t;
  }
  return horizon;
}

}  // namespace evolve
