#pragma once
/// @file
/// Word-level tokenizer of language instructions: lower-cased words split on spaces and
/// punctuation, looked up in a fixed vocabulary (every word of the benchmark's 40
/// instructions, sorted) with id 0 for unknown words. It also numbers the word pairs
/// (bigrams) of that corpus, for an encoder that reads word order (VisionLanguageEncoder with
/// bigrams), id 0 for a pair the corpus does not hold. Immutable; thread-safe.

#include <cstdint>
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
  /// The ids of each pair of consecutive word ids of `words` (an Encode result), in order:
  /// words.size() - 1 of them (none for one word). Word ids outside [0, vocab) throw.
  std::vector<int> Bigrams(const std::vector<int>& words) const;
  /// Distinct bigrams of the corpus, plus 1 for unknown.
  int bigram_vocab_size() const { return static_cast<int>(bigram_ids_.size()) + 1; }
  /// FNV-1a of the vocabulary, so a checkpoint can tell a different vocabulary apart.
  uint64_t fingerprint() const;

 private:
  static std::vector<std::string> Split(const std::string& text);
  std::vector<std::string> words_;  // words_[0] = "<unk>"
  std::unordered_map<std::string, int> ids_;
  std::unordered_map<int64_t, int> bigram_ids_;  // first * vocab + second -> id in [1, n]
};

}  // namespace evolve
