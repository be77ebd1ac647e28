#pragma once
/// @file
/// Word-level tokenizer of language instructions: lower-cased words split on spaces and
/// punctuation, looked up in a fixed vocabulary (every word of the benchmark's 40
/// instructions, sorted) with id 0 for unknown words. Immutable; thread-safe.

#include <string>
#include <unordered_map>
#include <vector>

namespace evolve {

class InstructionTokenizer {
 public:
  /// The vocabulary of all benchmark instructions.
  static const InstructionTokenizer& Benchmark();
  explicit InstructionTokenizer(const std::vector<std::string>& corpus);
  std::vector<int> Encode(const std::string& text) const;
  int vocab_size() const { return static_cast<int>(words_.size()); }
  /// FNV-1a of the vocabulary, so a checkpoint can tell a different vocabulary apart.
  uint64_t fingerprint() const;

 private:
  static std::vector<std::string> Split(const std::string& text);
  std::vector<std::string> words_;  // words_[0] = "<unk>"
  std::unordered_map<std::string, int> ids_;
};

}  // namespace evolve
