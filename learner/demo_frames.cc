#include "learner/demo_frames.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "learner/nn/atomic_file.h"

namespace evolve {
namespace {

constexpr char kMagic[4] = {'E', 'V', 'D', 'A'};
constexpr uint32_t kVersion = 1;

uint64_t Fnv1a(const std::string& bytes, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ static_cast<uint8_t>(bytes[i])) * 1099511628211ull;
  return h;
}

template <typename T>
void Put(std::string* out, const T& v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof v);
}

// Reads sequentially from a byte string; every read checks the length.
struct Reader {
  const std::string& bytes;
  size_t pos = 0;
  template <typename T>
  T Get() {
    T v;
    Raw(&v, sizeof v);
    return v;
  }
  void Raw(void* dst, size_t n) {
    if (pos + n > bytes.size()) throw std::runtime_error("truncated at byte " + std::to_string(pos));
    std::memcpy(dst, bytes.data() + pos, n);
    pos += n;
  }
};

}  // namespace

DemoFrames DemoFrames::FromDataset(const SftDataset& data, int max_frames) {
  if (max_frames < 1) throw std::invalid_argument("demo frames: max_frames must be >= 1, got " + std::to_string(max_frames));
  DemoFrames out;
  out.image = data.image();
  out.instruction_tokens = data.instruction_tokens();
  const size_t n = data.frames().size();
  const size_t keep = std::min(n, static_cast<size_t>(max_frames));
  out.frames.reserve(keep);
  for (size_t k = 0; k < keep; ++k) out.frames.push_back(data.frames()[k * n / keep]);
  return out;
}

bool DemoFrames::Save(const std::string& path, std::string* error) const {
  std::string b;
  const size_t pixels = static_cast<size_t>(image) * image * 3;
  b.reserve(64 + frames.size() * (2 * pixels + 4 * (1 + kTokens + kProprioDims)));
  b.append(kMagic, 4);
  Put(&b, kVersion);
  Put(&b, static_cast<int32_t>(image));
  Put(&b, static_cast<int32_t>(frames.size()));
  Put(&b, static_cast<int32_t>(instruction_tokens.size()));
  for (const auto& t : instruction_tokens) {
    Put(&b, static_cast<int32_t>(t.size()));
    for (int x : t) Put(&b, static_cast<int32_t>(x));
  }
  for (const auto& f : frames) {
    if (f.agentview.size() != pixels || f.eye_in_hand.size() != pixels) {
      *error = path + ": a frame's images are not " + std::to_string(image) + " px";
      return false;
    }
    Put(&b, static_cast<int32_t>(f.tokens_index));
    for (int x : f.target) Put(&b, static_cast<int32_t>(x));
    for (float x : f.proprio) Put(&b, x);
    b.append(reinterpret_cast<const char*>(f.agentview.data()), pixels);
    b.append(reinterpret_cast<const char*>(f.eye_in_hand.data()), pixels);
  }
  Put(&b, Fnv1a(b, b.size()));
  return nn::AtomicWriteFile(path, b, error);
}

bool DemoFrames::Load(const std::string& path, DemoFrames* out, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open the demonstration frames";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  try {
    if (bytes.size() < 4 + 4 + 12 + 8 || std::memcmp(bytes.data(), kMagic, 4) != 0)
      throw std::runtime_error("not a demonstration-frames file (no EVDA header)");
    uint64_t sum;
    std::memcpy(&sum, bytes.data() + bytes.size() - 8, 8);
    if (sum != Fnv1a(bytes, bytes.size() - 8)) throw std::runtime_error("checksum mismatch (damaged or truncated)");
    Reader r{bytes, 4};
    const uint32_t version = r.Get<uint32_t>();
    if (version != kVersion)
      throw std::runtime_error("version " + std::to_string(version) + ", this build reads " + std::to_string(kVersion));
    DemoFrames d;
    d.image = r.Get<int32_t>();
    const int32_t frames = r.Get<int32_t>(), instructions = r.Get<int32_t>();
    if (d.image < 1 || d.image > 1024 || frames < 0 || instructions < 0)
      throw std::runtime_error("bad header: image " + std::to_string(d.image) + ", frames " + std::to_string(frames) +
                               ", instructions " + std::to_string(instructions));
    for (int i = 0; i < instructions; ++i) {
      const int32_t n = r.Get<int32_t>();
      if (n < 0 || n > 4096) throw std::runtime_error("instruction " + std::to_string(i) + ": " + std::to_string(n) + " tokens");
      std::vector<int> t(n);
      for (int& x : t) x = r.Get<int32_t>();
      d.instruction_tokens.push_back(std::move(t));
    }
    const size_t pixels = static_cast<size_t>(d.image) * d.image * 3;
    d.frames.resize(frames);
    for (int i = 0; i < frames; ++i) {
      auto& f = d.frames[i];
      f.tokens_index = r.Get<int32_t>();
      if (f.tokens_index < 0 || f.tokens_index >= instructions)
        throw std::runtime_error("frame " + std::to_string(i) + ": instruction index " + std::to_string(f.tokens_index) +
                                 " outside [0, " + std::to_string(instructions) + ")");
      for (int& x : f.target) x = r.Get<int32_t>();
      for (float& x : f.proprio) x = r.Get<float>();
      f.agentview.resize(pixels);
      f.eye_in_hand.resize(pixels);
      r.Raw(f.agentview.data(), pixels);
      r.Raw(f.eye_in_hand.data(), pixels);
    }
    if (r.pos != bytes.size() - 8) throw std::runtime_error(std::to_string(bytes.size() - 8 - r.pos) + " bytes left over");
    *out = std::move(d);
    return true;
  } catch (const std::exception& e) {
    *error = path + ": " + e.what();
    return false;
  }
}

}  // namespace evolve
