#include "learner/instruction_tokenizer.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <stdexcept>

#include "actor/sim/suites.h"

namespace evolve {

std::vector<std::string> InstructionTokenizer::Split(const std::string& text) {
  std::vector<std::string> out;
  std::string w;
  for (char ch : text) {
    if (std::isalnum(static_cast<unsigned char>(ch))) {
      w += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    } else if (!w.empty()) {
      out.push_back(w);
      w.clear();
    }
  }
  if (!w.empty()) out.push_back(w);
  return out;
}

InstructionTokenizer::InstructionTokenizer(const std::vector<std::string>& corpus) {
  std::set<std::string> all;
  for (const auto& t : corpus)
    for (auto& w : Split(t)) all.insert(w);
  words_.push_back("<unk>");
  words_.insert(words_.end(), all.begin(), all.end());
  for (size_t i = 0; i < words_.size(); ++i) ids_[words_[i]] = static_cast<int>(i);
  // Bigrams numbered in sorted order of (first, second) word id, so the ids are a function
  // of the vocabulary alone.
  std::set<int64_t> pairs;
  const int64_t v = vocab_size();
  for (const auto& t : corpus) {
    const std::vector<int> w = Encode(t);
    for (size_t i = 1; i < w.size(); ++i) pairs.insert(w[i - 1] * v + w[i]);
  }
  int next = 1;
  for (int64_t p : pairs) bigram_ids_[p] = next++;
}

std::vector<int> InstructionTokenizer::Bigrams(const std::vector<int>& words) const {
  const int64_t v = vocab_size();
  std::vector<int> out;
  for (size_t i = 0; i < words.size(); ++i) {
    if (words[i] < 0 || words[i] >= v)
      throw std::out_of_range("word id " + std::to_string(words[i]) + " outside [0, " + std::to_string(v) + ")");
    if (i == 0) continue;
    auto it = bigram_ids_.find(words[i - 1] * v + words[i]);
    out.push_back(it == bigram_ids_.end() ? 0 : it->second);
  }
  return out;
}

const InstructionTokenizer& InstructionTokenizer::Benchmark() {
  static const InstructionTokenizer tokenizer([] {
    std::vector<std::string> corpus;
    for (const auto& s : AllSuites())
      for (const auto& t : s.tasks) corpus.push_back(t.instruction);
    return corpus;
  }());
  return tokenizer;
}

std::vector<int> InstructionTokenizer::Encode(const std::string& text) const {
  std::vector<int> out;
  for (const auto& w : Split(text)) {
    auto it = ids_.find(w);
    out.push_back(it == ids_.end() ? 0 : it->second);
  }
  return out;
}

uint64_t InstructionTokenizer::fingerprint() const {
  uint64_t h = 1469598103934665603ull;
  for (const auto& w : words_) {
    for (unsigned char c : w) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xff) * 1099511628211ull;
  }
  return h;
}

}  // namespace evolve
