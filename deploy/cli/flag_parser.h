#pragma once
/// @file
/// FlagParser: declarative `--name value` command-line flags with typed accessors and a
/// generated `--help` text. Not thread-safe; build and parse on one thread, then read.
/// Parse() throws UsageError on an unknown flag, a missing value or a value of the wrong
/// type; the message names the flag, what was given and what is accepted.

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace evolve {

/// A mistake in how a command was called; mains print what() and exit with status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class FlagParser {
 public:
  /// @param program the command as the user types it ("evolve render").
  /// @param summary one line on what the command does.
  FlagParser(std::string program, std::string summary);

  // Declares a flag taking a value; `default_value` empty and `required` true means the
  // user must give it.
  void Add(const std::string& name, const std::string& default_value, const std::string& help,
           bool required = false);
  // Declares a boolean switch (present or absent).
  void AddSwitch(const std::string& name, const std::string& help);

  /// Parses argv[first..argc). Returns false when --help was asked for (help text printed).
  bool Parse(int argc, char** argv, int first = 1);

  std::string Get(const std::string& name) const;
  bool Has(const std::string& name) const;  ///< given explicitly on the command line
  bool Switch(const std::string& name) const;
  /// Integer value, checked against [lo, hi]; throws UsageError otherwise.
  long long GetInt(const std::string& name, long long lo, long long hi) const;
  double GetDouble(const std::string& name, double lo, double hi) const;
  /// Number in [lo, hi], or nullopt where the value is one of `words` (e.g. {"auto", "off"};
  /// Get() says which); throws UsageError naming them and the range otherwise.
  std::optional<double> GetDoubleOr(const std::string& name, const std::vector<std::string>& words, double lo,
                                    double hi) const;
  /// Integer in [lo, hi], or nullopt where the value is `word` (e.g. "auto"; none when empty);
  /// throws UsageError naming both otherwise.
  std::optional<long long> GetIntOr(const std::string& name, const std::string& word, long long lo, long long hi) const;
  std::string Help() const;

 private:
  struct Flag {
    std::string default_value, help, value;
    bool required = false, is_switch = false, given = false;
  };
  const Flag& Find(const std::string& name) const;
  std::string program_, summary_;
  std::vector<std::string> order_;
  std::map<std::string, Flag> flags_;
};

}  // namespace evolve
