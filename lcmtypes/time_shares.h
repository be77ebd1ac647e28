#pragma once
/// @file
/// TimeShares: where a process's wall time goes (issue 15 §2). A process names what it is
/// doing with a scope (`auto t = shares.Measure("physics");`) and the seconds add up per
/// name; whatever no scope covered is waiting. The totals go into the process's counters
/// (`time_<name>_s`, `time_wall_s`), hence into heartbeats and `processes/*.json`, where
/// `evolve bench ttt` turns them into shares. Scopes of one TimeShares must not overlap (an
/// inner one would count twice). Header-only, so that every layer can use it; one thread
/// per TimeShares (a worker thread measures into its own and the owner Adds it).

#include <chrono>
#include <map>
#include <string>

namespace evolve {

class TimeShares {
 public:
  using Clock = std::chrono::steady_clock;

  /// Adds the seconds from construction to destruction to one name.
  class Scope {
   public:
    Scope(TimeShares* owner, const char* name) : owner_(owner), name_(name), start_(Clock::now()) {}
    ~Scope() {
      if (owner_) owner_->Add(name_, std::chrono::duration<double>(Clock::now() - start_).count());
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    TimeShares* owner_;
    const char* name_;
    Clock::time_point start_;
  };

  TimeShares() : start_(Clock::now()) {}

  /// A scope for `name` (a string literal: it is kept by pointer until the scope ends).
  /// Measure on a null TimeShares is allowed through the free function below.
  Scope Measure(const char* name) { return Scope(this, name); }
  void Add(const std::string& name, double seconds) { seconds_[name] += seconds; }
  /// Seconds per name so far.
  const std::map<std::string, double>& seconds() const { return seconds_; }
  /// Seconds since construction.
  double wall() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  /// `time_<name>_s` for every name, `time_wall_s`, and `time_wait_s` (wall less the rest).
  void AddCounters(std::map<std::string, double>* counters) const {
    double covered = 0;
    for (const auto& [name, s] : seconds_) {
      (*counters)["time_" + name + "_s"] = s;
      covered += s;
    }
    const double w = wall();
    (*counters)["time_wall_s"] = w;
    (*counters)["time_wait_s"] = w > covered ? w - covered : 0.0;
  }

 private:
  Clock::time_point start_;
  std::map<std::string, double> seconds_;
};

/// A scope on `shares` when it is not null, else one that measures nothing.
inline TimeShares::Scope MeasureIf(TimeShares* shares, const char* name) { return TimeShares::Scope(shares, name); }

}  // namespace evolve
