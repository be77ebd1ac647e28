#include "deploy/cli/flag_parser.h"

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace evolve {

FlagParser::FlagParser(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {}

void FlagParser::Add(const std::string& name, const std::string& default_value,
                     const std::string& help, bool required) {
  order_.push_back(name);
  Flag& f = flags_[name];
  f.default_value = default_value;
  f.value = default_value;
  f.help = help;
  f.required = required;
}

void FlagParser::AddSwitch(const std::string& name, const std::string& help) {
  order_.push_back(name);
  Flag& f = flags_[name];
  f.help = help;
  f.is_switch = true;
}

bool FlagParser::Parse(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << Help();
      return false;
    }
    if (arg.rfind("--", 0) != 0) {
      throw UsageError(program_ + ": unexpected argument '" + arg + "' (flags start with --; see --help)");
    }
    std::string name = arg.substr(2), value;
    bool inline_value = false;
    if (auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      inline_value = true;
    }
    auto it = flags_.find(name);
    if (it == flags_.end()) {
      std::string known;
      for (const auto& n : order_) known += " --" + n;
      throw UsageError(program_ + ": unknown flag --" + name + "; accepted:" + known);
    }
    Flag& f = it->second;
    if (f.is_switch) {
      if (inline_value) throw UsageError(program_ + ": --" + name + " takes no value");
      f.given = true;
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= argc) throw UsageError(program_ + ": --" + name + " needs a value (" + f.help + ")");
      value = argv[++i];
    }
    f.value = value;
    f.given = true;
  }
  for (const auto& n : order_) {
    const Flag& f = flags_.at(n);
    if (f.required && !f.given) {
      throw UsageError(program_ + ": --" + n + " is required (" + f.help + ")");
    }
  }
  return true;
}

const FlagParser::Flag& FlagParser::Find(const std::string& name) const {
  auto it = flags_.find(name);
  if (it == flags_.end()) throw std::logic_error("flag --" + name + " was never declared");
  return it->second;
}

std::string FlagParser::Get(const std::string& name) const { return Find(name).value; }
bool FlagParser::Has(const std::string& name) const { return Find(name).given; }
bool FlagParser::Switch(const std::string& name) const { return Find(name).given; }

long long FlagParser::GetInt(const std::string& name, long long lo, long long hi) const {
  return *GetIntOr(name, "", lo, hi);
}

std::optional<long long> FlagParser::GetIntOr(const std::string& name, const std::string& word, long long lo,
                                             long long hi) const {
  const std::string v = Get(name);
  if (!word.empty() && v == word) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  long long x = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || errno != 0) {
    throw UsageError(program_ + ": --" + name + " must be " +
                     (word.empty() ? "an integer"
                                   : "'" + word + "' or an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]") +
                     ", got '" + v + "'");
  }
  if (x < lo || x > hi) {
    throw UsageError(program_ + ": --" + name + " must be in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "], got " + v);
  }
  return x;
}

double FlagParser::GetDouble(const std::string& name, double lo, double hi) const {
  return *GetDoubleOr(name, {}, lo, hi);
}

std::optional<double> FlagParser::GetDoubleOr(const std::string& name, const std::vector<std::string>& words, double lo,
                                              double hi) const {
  const std::string v = Get(name);
  if (std::find(words.begin(), words.end(), v) != words.end()) return std::nullopt;
  char* end = nullptr;
  double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0') {
    std::ostringstream os;
    os << program_ << ": --" << name << " must be ";
    if (words.empty()) {
      os << "a number";
    } else {
      for (size_t i = 0; i < words.size(); ++i) os << (i == 0 ? "'" : ", '") << words[i] << "'";
      os << " or a number in [" << lo << ", " << hi << "]";
    }
    os << ", got '" << v << "'";
    throw UsageError(os.str());
  }
  if (!(x >= lo && x <= hi)) {
    std::ostringstream os;
    os << program_ << ": --" << name << " must be in [" << lo << ", " << hi << "], got " << v;
    throw UsageError(os.str());
  }
  return x;
}

std::string FlagParser::Help() const {
  std::ostringstream os;
  os << "usage: " << program_ << " [flags]\n" << summary_ << "\n\nflags:\n";
  for (const auto& n : order_) {
    const Flag& f = flags_.at(n);
    std::string lhs = "  --" + n + (f.is_switch ? "" : " VALUE");
    os << lhs << std::string(lhs.size() < 26 ? 26 - lhs.size() : 1, ' ') << f.help;
    if (f.required) os << " (required)";
    else if (!f.is_switch && !f.default_value.empty()) os << " (default: " << f.default_value << ")";
    os << "\n";
  }
  os << "  --help                  show this text\n";
  return os.str();
}

}  // namespace evolve
